#pragma once
// Visual words for appearance-based loop detection, with an incremental vocabulary (no
// pre-trained file): each ORB descriptor is quantised to the nearest existing word within
// `max_distance` bits, found through multi-table LSH (random bit subsets), or becomes a new word.
// An inverted index maps words to the nodes that saw them. Hypotheses are scored with TF-IDF: a
// node's score is the sum over the words it shares with the query of log(N / n_w), N the nodes in
// the index and n_w those with word w, normalised by the query's score against itself; words in
// more than max_word_nodes nodes are left out as stop words. This is a
// documented simpler rule than RTAB-Map's Bayesian filter; geometric verification decides.
#include <cstdint>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <vector>

namespace fusionmap::mapping {

struct VocabularyOptions {
  int tables = 8;           ///< LSH tables.
  int bits_per_key = 14;    ///< Descriptor bits sampled per table key.
  int max_distance = 50;    ///< Hamming bits within which a descriptor is that word.
  /// Words seen by more nodes than this are stop words (the floor's pattern, a plain wall): they
  /// say little about where the robot is, and scoring them would cost time growing with the map.
  int max_word_nodes = 50;
  /// A bucket keeps at most this many words (ORB bits are far from uniform, so some keys are
  /// hot); the rest are found through the other tables. This bounds the search per descriptor.
  int max_bucket = 32;
};

struct LoopHypothesis {
  int node = -1;          ///< Node index (as added), -1 when none.
  double score = 0.0;     ///< Normalised TF-IDF score, 0..1.
};

class Vocabulary {
 public:
  explicit Vocabulary(const VocabularyOptions& opt = {});

  /// Quantises a node's descriptors (CV_8U rows of 32 bytes) into word ids, adding new words.
  std::vector<int> quantise(const cv::Mat& descriptors);
  /// The same without adding words: -1 for a descriptor no word is near (localization, which
  /// must not grow the map's vocabulary).
  std::vector<int> lookup(const cv::Mat& descriptors) const;
  /// Adds node `node`'s words to the inverted index (working memory). Nodes are map indices, and
  /// a node may leave (remove_node, to long-term memory) and come back.
  void add_node(int node, const std::vector<int>& words);
  void remove_node(int node, const std::vector<int>& words);
  /// The best-scoring node among nodes [0, searchable) in the index for these words.
  LoopHypothesis best_match(const std::vector<int>& words, int searchable) const;
  /// Adds words with these descriptors (rows), in order, as quantise() would have created them:
  /// a stored vocabulary restored.
  void restore_words(const cv::Mat& descriptors);
  /// Descriptors of words [first, words()), for storing the ones a node created.
  cv::Mat descriptors_from(int first) const { return word_desc_.rowRange(first, word_desc_.rows).clone(); }

  int words() const { return static_cast<int>(word_desc_.rows); }
  int nodes() const { return nodes_; }  ///< Nodes in the index.

 private:
  uint32_t key(const uchar* d, int table) const;
  int nearest(const uchar* d) const;  ///< The nearest word within max_distance, -1 when none.
  int add_word(const uchar* d);

  VocabularyOptions opt_;
  std::vector<std::vector<int>> bit_index_;  ///< [table][bit]: which descriptor bits make its key.
  std::vector<std::unordered_map<uint32_t, std::vector<int>>> buckets_;
  cv::Mat word_desc_;                        ///< One row per word.
  std::vector<std::vector<int>> postings_;   ///< [word]: nodes that saw it (ascending, unique).
  int nodes_ = 0;
};

}  // namespace fusionmap::mapping

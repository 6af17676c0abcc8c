#include "mapping/vocabulary.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core/hal/hal.hpp>
#include <set>

#include "core/rng.hpp"

namespace fusionmap::mapping {

Vocabulary::Vocabulary(const VocabularyOptions& opt) : opt_(opt), buckets_(opt.tables), word_desc_(0, 32, CV_8U) {
  Rng rng(17, "vocabulary");  // Fixed: the same descriptors always give the same words.
  for (int t = 0; t < opt_.tables; ++t) {
    std::vector<int> bits(256);
    for (int b = 0; b < 256; ++b) bits[b] = b;
    for (int b = 255; b > 0; --b) std::swap(bits[b], bits[static_cast<int>(rng.uniform() * (b + 1)) % (b + 1)]);
    bits.resize(opt_.bits_per_key);
    bit_index_.push_back(bits);
  }
}

uint32_t Vocabulary::key(const uchar* d, int table) const {
  uint32_t k = 0;
  for (int b : bit_index_[table]) k = (k << 1) | ((d[b >> 3] >> (b & 7)) & 1u);
  return k;
}

int Vocabulary::nearest(const uchar* d) const {
  int best = -1, best_dist = opt_.max_distance + 1;
  for (int t = 0; t < opt_.tables; ++t) {
    const auto it = buckets_[t].find(key(d, t));
    if (it == buckets_[t].end()) continue;
    for (int w : it->second) {
      const int dist = cv::hal::normHamming(d, word_desc_.ptr<uchar>(w), 32);
      if (dist < best_dist) {
        best_dist = dist;
        best = w;
      }
    }
  }
  return best;
}

std::vector<int> Vocabulary::quantise(const cv::Mat& descriptors) {
  std::vector<int> out;
  out.reserve(descriptors.rows);
  for (int i = 0; i < descriptors.rows; ++i) {
    const int w = nearest(descriptors.ptr<uchar>(i));
    out.push_back(w >= 0 ? w : add_word(descriptors.ptr<uchar>(i)));
  }
  return out;
}

std::vector<int> Vocabulary::lookup(const cv::Mat& descriptors) const {
  std::vector<int> out;
  out.reserve(descriptors.rows);
  for (int i = 0; i < descriptors.rows; ++i) out.push_back(nearest(descriptors.ptr<uchar>(i)));
  return out;
}

int Vocabulary::add_word(const uchar* d) {
  const int id = word_desc_.rows;
  word_desc_.push_back(cv::Mat(1, 32, CV_8U, const_cast<uchar*>(d)));
  postings_.emplace_back();
  for (int t = 0; t < opt_.tables; ++t) {
    std::vector<int>& bucket = buckets_[t][key(d, t)];
    if (static_cast<int>(bucket.size()) < opt_.max_bucket) bucket.push_back(id);
  }
  return id;
}

void Vocabulary::restore_words(const cv::Mat& descriptors) {
  for (int i = 0; i < descriptors.rows; ++i) add_word(descriptors.ptr<uchar>(i));
}

void Vocabulary::add_node(int node, const std::vector<int>& words) {
  const std::set<int> unique(words.begin(), words.end());
  for (int w : unique) {
    if (w < 0 || w >= static_cast<int>(postings_.size())) continue;
    std::vector<int>& p = postings_[w];
    p.insert(std::lower_bound(p.begin(), p.end(), node), node);  // Usually at the end (the newest node).
  }
  ++nodes_;
}

void Vocabulary::remove_node(int node, const std::vector<int>& words) {
  const std::set<int> unique(words.begin(), words.end());
  for (int w : unique) {
    if (w < 0 || w >= static_cast<int>(postings_.size())) continue;
    std::vector<int>& p = postings_[w];
    const auto it = std::lower_bound(p.begin(), p.end(), node);
    if (it != p.end() && *it == node) p.erase(it);
  }
  --nodes_;
}

LoopHypothesis Vocabulary::best_match(const std::vector<int>& words, int searchable) const {
  LoopHypothesis h;
  if (searchable <= 0 || nodes_ == 0) return h;
  const std::set<int> unique(words.begin(), words.end());
  std::unordered_map<int, double> score;
  double self = 0.0;
  for (int w : unique) {
    if (w < 0 || w >= static_cast<int>(postings_.size()) || postings_[w].empty()) continue;
    if (static_cast<int>(postings_[w].size()) > opt_.max_word_nodes) continue;  // A stop word.
    const double idf = std::log(static_cast<double>(nodes_ + 1) / static_cast<double>(postings_[w].size()));
    self += idf;
    for (int n : postings_[w]) {
      if (n < searchable) score[n] += idf;
    }
  }
  for (const auto& [n, s] : score) {
    if (s > h.score || (s == h.score && n < h.node)) {
      h.node = n;
      h.score = s;
    }
  }
  if (self > 0) h.score /= self;
  return h;
}

}  // namespace fusionmap::mapping

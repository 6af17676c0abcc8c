#pragma once
// A reader of ROS 1 bag files (format 2.0), without ROS: connection records and message data
// records, in chunks that are uncompressed, bz2- or lz4-compressed. Index records are skipped, so
// a bag whose index was never written (a recorder killed before it closed the bag) reads like any
// other; messages are returned in file order (within a chunk, as written). A bag cut short is
// read up to the last whole record, and the cut tail is counted in Bag::truncated_bytes. Anything
// else corrupt is an Error naming the file and the byte offset.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace fusionmap {

struct BagConnection {
  uint32_t id = 0;
  std::string topic;
  std::string type;       ///< e.g. "sensor_msgs/Imu".
  std::string md5sum;
  std::string definition;  ///< The message definition text the recorder stored.
};

struct BagMessage {
  uint32_t connection = 0;
  double t_record = 0.0;          ///< Time the message was recorded, s.
  std::vector<uint8_t> data;      ///< The serialised message.
};

struct Bag {
  std::map<uint32_t, BagConnection> connections;
  std::vector<BagMessage> messages;
  long chunks = 0;
  /// Bytes at the end of the file that do not complete a record (a bag cut short), dropped.
  long truncated_bytes = 0;
  /// Messages of one topic, in file order.
  std::vector<const BagMessage*> on_topic(const std::string& topic) const;
};

Bag read_bag(const std::string& path);
/// The same from bytes in memory; `name` stands for the file in error messages.
Bag parse_bag(const std::vector<uint8_t>& bytes, const std::string& name);

}  // namespace fusionmap

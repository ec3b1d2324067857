// The structure of a ROS bag (format 2.0), checked before rosbag opens it. rosbag trusts every length and offset
// of the file: a record header length is allocated before it is read, a chunk's declared size is allocated before
// it is decompressed, an index entry's offset is read from the chunk without a bounds check, ros::Header::parse
// reads each field length past its header, and an index entry of an unknown connection makes its error message
// dereference a null pointer. checkBagFile reads the records exactly as rosbag's reader goes through them (the file
// header, the connection and chunk-info records at index_pos, each chunk and the index records after it) and
// refuses a bag in which any of these would go wrong, so that rosbag::Bag only ever opens files it can read safely.
// The messages themselves are checked by bag_messages.hpp.
//
// Only format 2.0 is read (every rosbag since ROS C Turtle writes it); compression none, bz2 or lz4; no encryption.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace kt_cosserat_sim {
namespace bag {

// A bag that cannot be read; the message starts with the file's name and names the record or message.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bounds of the records of a bag. rosbag writes record headers of a few dozen bytes, connection headers of a
// message definition's size (a few KiB; ros::Header::parse refuses any field above 1 000 000 bytes) and chunks of
// 768 KiB (its default threshold) plus at most one message.
constexpr std::uint32_t kMaxRecordHeaderBytes = 64 * 1024;
constexpr std::uint32_t kMaxConnectionHeaderBytes = 1024 * 1024;
constexpr std::uint32_t kMaxChunkBytes = 16 * 1024 * 1024;  // uncompressed, and compressed

// Throws BagError("<path>: <problem>") when the file is not a bag that rosbag reads safely: not format 2.0, a
// record or field cut short or running past its file, chunk or header, a bound above exceeded, an encrypted or
// unindexed bag, an unknown compression, a chunk that does not decompress to its declared size, a connection id
// that no connection record declares, an index entry that does not point at a message record of its connection,
// or a time whose nanoseconds are 1e9 or more. Memory: one chunk and its decompressed copy at a time.
void checkBagFile(const std::string& path);

}  // namespace bag
}  // namespace kt_cosserat_sim

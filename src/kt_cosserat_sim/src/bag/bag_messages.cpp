#include "kt_cosserat_sim/bag_messages.hpp"

#include <cstring>

namespace kt_cosserat_sim {
namespace bag {
namespace {

// A walk over a serialized message in its fields' order (ROS 1 serialization: fixed-size fields as they are, each
// string and variable-length array after a uint32 count, little-endian).
class SerializedWalk {
 public:
  SerializedWalk(const std::vector<std::uint8_t>& bytes, const std::string& where) : bytes_(bytes), where_(where) {}

  void fixed(std::size_t size, const char* field) { take(size, field); }

  // A variable-length array's count: at most `max` elements of `element_size` bytes that fit in what is left.
  std::uint32_t count(const char* field, std::uint32_t max, std::size_t element_size) {
    const std::uint32_t n = prefix(field);
    if (n > max) {
      throw BagError(where_ + ": " + field + " has " + std::to_string(n) + " elements; at most " + std::to_string(max) +
                     " are read");
    }
    if (n > left() / element_size) {
      throw BagError(where_ + ": " + field + " has " + std::to_string(n) + " elements of at least " +
                     std::to_string(element_size) + " bytes, and " + std::to_string(left()) +
                     " bytes are left in the message");
    }
    return n;
  }

  void string(const char* field) {
    const std::uint32_t n = prefix(field);
    if (n > left()) {
      throw BagError(where_ + ": " + field + " has " + std::to_string(n) + " bytes, and " + std::to_string(left()) +
                     " are left in the message");
    }
    fixed(n, field);
  }

  void header() {
    fixed(12, "header.seq/stamp");
    string("header.frame_id");
  }

  void end() const {
    if (left() != 0) throw BagError(where_ + ": " + std::to_string(left()) + " bytes after the last field");
  }

 private:
  std::size_t left() const { return bytes_.size() - pos_; }
  std::uint32_t prefix(const char* field) {
    std::uint32_t n = 0;
    std::memcpy(&n, take(4, field), 4);  // little-endian, as on the x86 and ARM hosts ROS 1 runs on
    return n;
  }
  const std::uint8_t* take(std::size_t size, const char* field) {
    if (size > left()) {
      throw BagError(where_ + ": the message ends inside " + field + " (" + std::to_string(size) + " bytes, " +
                     std::to_string(left()) + " left)");
    }
    const std::uint8_t* at = bytes_.data() + pos_;
    pos_ += size;
    return at;
  }

  const std::vector<std::uint8_t>& bytes_;
  const std::string& where_;
  std::size_t pos_ = 0;
};

constexpr std::size_t kPointBytes = 3 * 8;
constexpr std::size_t kPoseBytes = 7 * 8;
constexpr std::size_t kTensionBytes = 4 * 8;  // float64[4]

}  // namespace

template <>
void checkSerialized<geometry_msgs::PointStamped>(const std::vector<std::uint8_t>& bytes, const std::string& where) {
  SerializedWalk walk(bytes, where);
  walk.header();
  walk.fixed(kPointBytes, "point");
  walk.end();
}

template <>
void checkSerialized<geometry_msgs::PoseStamped>(const std::vector<std::uint8_t>& bytes, const std::string& where) {
  SerializedWalk walk(bytes, where);
  walk.header();
  walk.fixed(kPoseBytes, "pose");
  walk.end();
}

template <>
void checkSerialized<kt_msgs::TendonForces>(const std::vector<std::uint8_t>& bytes, const std::string& where) {
  SerializedWalk walk(bytes, where);
  walk.header();
  walk.fixed(kTensionBytes, "tension");
  walk.end();
}

template <>
void checkSerialized<kt_msgs::LimbState>(const std::vector<std::uint8_t>& bytes, const std::string& where) {
  SerializedWalk walk(bytes, where);
  walk.header();
  walk.fixed(kTensionBytes, "tension");
  walk.fixed(kPoseBytes, "tip_pose");
  walk.fixed(kPointBytes * walk.count("backbone[]", kMaxBackboneNodes, kPointBytes), "backbone[]");
  walk.fixed(1 + 4 + 8, "converged/iterations/residual");
  walk.string("message");
  walk.end();
}

template <>
void checkSerialized<sensor_msgs::JointState>(const std::vector<std::uint8_t>& bytes, const std::string& where) {
  SerializedWalk walk(bytes, where);
  walk.header();
  const std::uint32_t names = walk.count("name[]", kMaxJointCount, 4);
  for (std::uint32_t i = 0; i < names; ++i) walk.string("name[]");
  for (const char* field : {"position[]", "velocity[]", "effort[]"}) {
    walk.fixed(8 * walk.count(field, kMaxJointCount, 8), field);
  }
  walk.end();
}

std::vector<std::uint8_t> serializedBytes(const rosbag::MessageInstance& instance, const std::string& where) {
  const std::uint32_t size = instance.size();
  if (size > kMaxMessageBytes) {
    throw BagError(where + ": " + std::to_string(size) + " bytes; at most " + std::to_string(kMaxMessageBytes) +
                   " are read");
  }
  std::vector<std::uint8_t> bytes(size);
  ros::serialization::OStream stream(bytes.data(), size);
  instance.write(stream);
  return bytes;
}

}  // namespace bag
}  // namespace kt_cosserat_sim

// Messages of a bag read with every length checked before anything is allocated. roscpp's deserialiser trusts the
// uint32 in front of each array and string: a JointState whose effort[] claims 2^29 + 1 doubles makes it allocate
// 4 GiB, and since the byte count it then copies wraps (8 (2^29 + 1) mod 2^32 = 8), the rest of the message is read
// from the wrong place, without an error. readMessage first walks the serialized bytes field by field: each length
// within its bound below and within the bytes left, the message used exactly. Only then is the message built, from
// those bytes. Call it on a bag that checkBagFile (bag_file_check.hpp) has accepted.
#pragma once

#include "kt_cosserat_sim/bag_file_check.hpp"

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/serialization.h>
#include <rosbag/message_instance.h>
#include <sensor_msgs/JointState.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace bag {

// Bounds of one message. A JointState names each joint of a robot (hundreds at most); limb_sim_node's LimbState
// holds one backbone point per solver node, at most kMaxSolverNodes (limb_parameters.hpp; 1e5 in bags recorded before
// it became 1e4), which is 2.4 MB.
constexpr std::uint32_t kMaxMessageBytes = 8 * 1024 * 1024;
constexpr std::uint32_t kMaxJointCount = 1024;  // name[], position[], velocity[], effort[] of sensor_msgs/JointState
constexpr std::uint32_t kMaxBackboneNodes = 200000;  // backbone[] of kt_msgs/LimbState

// Throws BagError("<where>: <field> ...") when `bytes` are not a serialized `Message` within the bounds above.
// Defined for the messages that the workspace's bag readers read (below); `where` names the bag, topic and message.
template <class Message>
void checkSerialized(const std::vector<std::uint8_t>& bytes, const std::string& where);
template <>
void checkSerialized<geometry_msgs::PointStamped>(const std::vector<std::uint8_t>&, const std::string&);
template <>
void checkSerialized<geometry_msgs::PoseStamped>(const std::vector<std::uint8_t>&, const std::string&);
template <>
void checkSerialized<kt_msgs::LimbState>(const std::vector<std::uint8_t>&, const std::string&);
template <>
void checkSerialized<kt_msgs::TendonForces>(const std::vector<std::uint8_t>&, const std::string&);
template <>
void checkSerialized<sensor_msgs::JointState>(const std::vector<std::uint8_t>&, const std::string&);

// The serialized message of `instance`: BagError when it is larger than kMaxMessageBytes.
std::vector<std::uint8_t> serializedBytes(const rosbag::MessageInstance& instance, const std::string& where);

// `instance` as a Message when its connection is of that type (data type and md5sum), nullopt when it is of
// another; BagError when its bytes are not a Message within the bounds.
template <class Message>
std::optional<Message> readMessage(const rosbag::MessageInstance& instance, const std::string& where) {
  if (instance.getDataType() != ros::message_traits::DataType<Message>::value() ||
      instance.getMD5Sum() != ros::message_traits::MD5Sum<Message>::value()) {
    return std::nullopt;
  }
  std::vector<std::uint8_t> bytes = serializedBytes(instance, where);
  checkSerialized<Message>(bytes, where);
  Message message;
  ros::serialization::IStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::deserialize(stream, message);
  return message;
}

}  // namespace bag
}  // namespace kt_cosserat_sim

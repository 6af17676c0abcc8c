#pragma once
// robot_localization/SetPose, the service robot_localization's nodes offer as `set_pose`
// (its srv/SetPose.srv: `geometry_msgs/PoseWithCovarianceStamped pose`, an empty response).
// robot_localization is not packaged for Debian, so its generated header is not available; this
// declares the same type for roscpp: the same name, fields, wire format and MD5 sum, so that a
// robot_localization client (rosservice, a navigation stack's initial-pose tool) calls
// fusionmap_node's set_pose unchanged.
//
// The MD5 sums follow genmsg's rule: a request's is the MD5 of its "md5text", here
// "<MD5 of geometry_msgs/PoseWithCovarianceStamped> pose"; an empty response's is the MD5 of ""; a
// service's is the MD5 of the two md5texts concatenated, here the request's. tests/ros/
// set_pose_client.cpp recomputes them from the message's own MD5 sum.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <ros/service_traits.h>

#include <boost/shared_ptr.hpp>
#include <string>

namespace robot_localization {

struct SetPoseRequest {
  geometry_msgs::PoseWithCovarianceStamped pose;
  using Ptr = boost::shared_ptr<SetPoseRequest>;
  using ConstPtr = boost::shared_ptr<SetPoseRequest const>;
};

struct SetPoseResponse {
  using Ptr = boost::shared_ptr<SetPoseResponse>;
  using ConstPtr = boost::shared_ptr<SetPoseResponse const>;
};

struct SetPose {
  using Request = SetPoseRequest;
  using Response = SetPoseResponse;
  Request request;
  Response response;
};

/// robot_localization's SetPose MD5 sums (genmsg's rule above).
inline const char* set_pose_md5() { return "4f3e0bbe7a24e1f929488cd1970222d3"; }
inline const char* empty_md5() { return "d41d8cd98f00b204e9800998ecf8427e"; }

}  // namespace robot_localization

namespace ros {
namespace message_traits {

template <>
struct IsMessage<robot_localization::SetPoseRequest> : TrueType {};
template <>
struct IsMessage<robot_localization::SetPoseResponse> : TrueType {};
template <>
struct IsFixedSize<robot_localization::SetPoseResponse> : TrueType {};

template <>
struct MD5Sum<robot_localization::SetPoseRequest> {
  static const char* value() { return robot_localization::set_pose_md5(); }
  static const char* value(const robot_localization::SetPoseRequest&) { return value(); }
};
template <>
struct DataType<robot_localization::SetPoseRequest> {
  static const char* value() { return "robot_localization/SetPoseRequest"; }
  static const char* value(const robot_localization::SetPoseRequest&) { return value(); }
};
template <>
struct Definition<robot_localization::SetPoseRequest> {
  static const char* value() {
    static const std::string text =
        "geometry_msgs/PoseWithCovarianceStamped pose\n\n"
        "================================================================================\n"
        "MSG: geometry_msgs/PoseWithCovarianceStamped\n" +
        std::string(Definition<geometry_msgs::PoseWithCovarianceStamped>::value());
    return text.c_str();
  }
  static const char* value(const robot_localization::SetPoseRequest&) { return value(); }
};

template <>
struct MD5Sum<robot_localization::SetPoseResponse> {
  static const char* value() { return robot_localization::empty_md5(); }
  static const char* value(const robot_localization::SetPoseResponse&) { return value(); }
};
template <>
struct DataType<robot_localization::SetPoseResponse> {
  static const char* value() { return "robot_localization/SetPoseResponse"; }
  static const char* value(const robot_localization::SetPoseResponse&) { return value(); }
};
template <>
struct Definition<robot_localization::SetPoseResponse> {
  static const char* value() { return "\n"; }
  static const char* value(const robot_localization::SetPoseResponse&) { return value(); }
};

}  // namespace message_traits

namespace serialization {

template <>
struct Serializer<robot_localization::SetPoseRequest> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.pose);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

template <>
struct Serializer<robot_localization::SetPoseResponse> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream&, T) {}
  ROS_DECLARE_ALLINONE_SERIALIZER
};

}  // namespace serialization

namespace service_traits {

template <>
struct MD5Sum<robot_localization::SetPose> {
  static const char* value() { return robot_localization::set_pose_md5(); }
  static const char* value(const robot_localization::SetPose&) { return value(); }
};
template <>
struct DataType<robot_localization::SetPose> {
  static const char* value() { return "robot_localization/SetPose"; }
  static const char* value(const robot_localization::SetPose&) { return value(); }
};
// A request and a response name their service.
template <>
struct MD5Sum<robot_localization::SetPoseRequest> {
  static const char* value() { return robot_localization::set_pose_md5(); }
  static const char* value(const robot_localization::SetPoseRequest&) { return value(); }
};
template <>
struct DataType<robot_localization::SetPoseRequest> {
  static const char* value() { return "robot_localization/SetPose"; }
  static const char* value(const robot_localization::SetPoseRequest&) { return value(); }
};
template <>
struct MD5Sum<robot_localization::SetPoseResponse> {
  static const char* value() { return robot_localization::set_pose_md5(); }
  static const char* value(const robot_localization::SetPoseResponse&) { return value(); }
};
template <>
struct DataType<robot_localization::SetPoseResponse> {
  static const char* value() { return "robot_localization/SetPose"; }
  static const char* value(const robot_localization::SetPoseResponse&) { return value(); }
};

}  // namespace service_traits
}  // namespace ros

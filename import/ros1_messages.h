#pragma once

// ROS 1 messages from their serialised bytes (as a bag stores them) through the
// generated message headers of Debian's libsensor-msgs-dev, libgeometry-msgs-dev,
// libnav-msgs-dev and libtf2-msgs-dev (ros::serialization), not by hand.
// ros1_messages.cc is compiled as C++17: those headers use
// std::allocator<void>::rebind, which C++20 removed. Keep this header C++17.

#include <cstddef>
#include <cstdint>

#include "import/ros_types.h"

namespace flue::import::ros1 {

// Decodes a message of `type` (not kUnknown) into `out`; image data goes to
// out.storage. flue::InputError when the bytes are too short for the type.
void Decode(RosType type, const std::uint8_t* data, std::size_t size, RosMessage& out);

}  // namespace flue::import::ros1

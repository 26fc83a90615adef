// The ros2msg schema text of a message type, as rosbag2 and Foxglove carry it in an MCAP file's
// schema record (schema encoding "ros2msg"): the type's own definition, one "TYPE name" line per
// field, then every message type it uses, each after a line of 80 '=' and "MSG: pkg/Type".
// Derived from fields.hpp, so the schema and the bytes a CDR writer puts out cannot disagree.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "vergence/topics/fields.hpp"

namespace vergence::topics {

// "geometry_msgs/msg/Pose" → "geometry_msgs/Pose", the form definitions refer to types by.
inline std::string short_type_name(std::string_view ros_type) {
  std::string out{ros_type};
  if (const auto at = out.find("/msg/"); at != std::string::npos) out.erase(at, 4);
  return out;
}

namespace detail {

template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {
  using Element = T;
  static constexpr std::size_t kSize = N;
};
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {
  using Element = T;
};

// The ros2msg name of a field's C++ type.
template <class T>
std::string field_type() {
  using U = std::remove_cv_t<T>;
  if constexpr (std::is_same_v<U, bool>)
    return "bool";
  else if constexpr (std::is_same_v<U, std::int8_t>)
    return "int8";
  else if constexpr (std::is_same_v<U, std::uint8_t>)
    return "uint8";
  else if constexpr (std::is_same_v<U, std::int16_t>)
    return "int16";
  else if constexpr (std::is_same_v<U, std::uint16_t>)
    return "uint16";
  else if constexpr (std::is_same_v<U, std::int32_t>)
    return "int32";
  else if constexpr (std::is_same_v<U, std::uint32_t>)
    return "uint32";
  else if constexpr (std::is_same_v<U, std::int64_t>)
    return "int64";
  else if constexpr (std::is_same_v<U, std::uint64_t>)
    return "uint64";
  else if constexpr (std::is_same_v<U, float>)
    return "float32";
  else if constexpr (std::is_same_v<U, double>)
    return "float64";
  else if constexpr (std::is_same_v<U, std::string>)
    return "string";
  else if constexpr (std::is_same_v<U, SharedBytes>)
    return "uint8[]";
  else if constexpr (IsArray<U>::value)
    return field_type<typename IsArray<U>::Element>() + "[" + std::to_string(IsArray<U>::kSize) +
           "]";
  else if constexpr (IsVector<U>::value)
    return field_type<typename IsVector<U>::Element>() + "[]";
  else {
    static_assert(RosMessage<U>, "a field of a type with no ros2msg name");
    return short_type_name(U::kRosType);
  }
}

template <class T>
std::string definition() {
  std::string out;
  const T m{};
  fields(m, [&](std::string_view name, const auto& field) {
    out += field_type<std::remove_cvref_t<decltype(field)>>() + " " + std::string{name} + "\n";
  });
  return out;
}

// The message types T uses (transitively), in first-use order, each once.
template <class T>
void dependencies(std::vector<std::string>& seen, std::string& text);

template <class T>
void add_dependency(std::vector<std::string>& seen, std::string& text) {
  using U = std::remove_cv_t<T>;
  if constexpr (IsArray<U>::value) {
    add_dependency<typename IsArray<U>::Element>(seen, text);
  } else if constexpr (IsVector<U>::value) {
    add_dependency<typename IsVector<U>::Element>(seen, text);
  } else if constexpr (RosMessage<U>) {
    const std::string name = short_type_name(U::kRosType);
    for (const auto& s : seen)
      if (s == name) return;
    seen.push_back(name);
    text += std::string(80, '=') + "\nMSG: " + name + "\n" + definition<U>();
    dependencies<U>(seen, text);
  }
}

template <class T>
void dependencies(std::vector<std::string>& seen, std::string& text) {
  const T m{};
  fields(m, [&](std::string_view, const auto& field) {
    add_dependency<std::remove_cvref_t<decltype(field)>>(seen, text);
  });
}

}  // namespace detail

template <RosMessage T>
std::string ros2msg_schema() {
  std::string text = detail::definition<T>();
  std::vector<std::string> seen{short_type_name(T::kRosType)};
  detail::dependencies<T>(seen, text);
  return text;
}

}  // namespace vergence::topics

#include "tools/viz/dds/idl_texts.h"

#include <map>
#include <mutex>
#include <regex>

#include "runtime/core/check.h"
#include "tools/viz/dds/ros2msg_texts.h"

namespace firefleet::viz {

const std::string& IdlTextOf(const std::string& type_name) {
  static std::mutex mutex;
  static std::map<std::string, std::string> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(type_name); it != cache.end()) return it->second;
  const size_t colon = type_name.rfind("::");
  const std::string short_name = colon == std::string::npos ? type_name : type_name.substr(colon + 2);
  const std::regex defines("\\bstruct\\s+" + short_name + "\\s*\\{");
  for (const IdlFile& f : IdlFiles()) {
    if (std::regex_search(f.text, defines)) return cache.emplace(type_name, f.text).first->second;
  }
  FIREFLEET_THROW("no IDL file of this build defines ", type_name);
}

}  // namespace firefleet::viz

namespace firefleet::viz {

const Ros2Msg& Ros2MsgOf(const std::string& idl_type) {
  for (const Ros2Msg& m : Ros2Msgs()) {
    if (idl_type == m.idl_type) return m;
  }
  FIREFLEET_THROW("no ROS 2 interface of this build for ", idl_type);
}

}  // namespace firefleet::viz

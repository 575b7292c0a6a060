#include "tools/viz/foxglove.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>

#include <nlohmann/json.hpp>

#include "runtime/core/check.h"

namespace firefleet::viz::foxglove {
namespace {

using Json = nlohmann::ordered_json;

// The facts: every Foxglove type that Grid and SceneUpdate use, its fields in order, as
// @foxglove/schemas (internal/schemas.ts) defines them. The JSON Schemas are generated from this
// table by the rules of that package's generateJsonSchema.
enum class Kind {
  kUint32,
  kInt32,
  kFloat64,
  kBool,
  kString,
  kBytes,
  kTime,
  kDuration,
  kNested,
  kEnum
};

struct Field {
  const char* name;
  Kind kind;
  const char* type = nullptr;  // kNested: the message, kEnum: the enum
  bool array = false;
};

const std::map<std::string, std::vector<Field>>& Messages() {
  using K = Kind;
  static const std::map<std::string, std::vector<Field>> kMessages = {
      {"Vector2", {{"x", K::kFloat64}, {"y", K::kFloat64}}},
      {"Vector3", {{"x", K::kFloat64}, {"y", K::kFloat64}, {"z", K::kFloat64}}},
      {"Point3", {{"x", K::kFloat64}, {"y", K::kFloat64}, {"z", K::kFloat64}}},
      {"Quaternion",
       {{"x", K::kFloat64}, {"y", K::kFloat64}, {"z", K::kFloat64}, {"w", K::kFloat64}}},
      {"Color", {{"r", K::kFloat64}, {"g", K::kFloat64}, {"b", K::kFloat64}, {"a", K::kFloat64}}},
      {"Pose", {{"position", K::kNested, "Vector3"}, {"orientation", K::kNested, "Quaternion"}}},
      {"KeyValuePair", {{"key", K::kString}, {"value", K::kString}}},
      {"PackedElementField",
       {{"name", K::kString}, {"offset", K::kUint32}, {"type", K::kEnum, "NumericType"}}},
      {"Grid",
       {{"timestamp", K::kTime},
        {"frame_id", K::kString},
        {"pose", K::kNested, "Pose"},
        {"column_count", K::kUint32},
        {"cell_size", K::kNested, "Vector2"},
        {"row_stride", K::kUint32},
        {"cell_stride", K::kUint32},
        {"fields", K::kNested, "PackedElementField", true},
        {"data", K::kBytes}}},
      {"SceneEntityDeletion",
       {{"timestamp", K::kTime},
        {"type", K::kEnum, "SceneEntityDeletionType"},
        {"id", K::kString}}},
      {"ArrowPrimitive",
       {{"pose", K::kNested, "Pose"},
        {"shaft_length", K::kFloat64},
        {"shaft_diameter", K::kFloat64},
        {"head_length", K::kFloat64},
        {"head_diameter", K::kFloat64},
        {"color", K::kNested, "Color"}}},
      {"CubePrimitive",
       {{"pose", K::kNested, "Pose"},
        {"size", K::kNested, "Vector3"},
        {"color", K::kNested, "Color"}}},
      {"SpherePrimitive",
       {{"pose", K::kNested, "Pose"},
        {"size", K::kNested, "Vector3"},
        {"color", K::kNested, "Color"}}},
      {"CylinderPrimitive",
       {{"pose", K::kNested, "Pose"},
        {"size", K::kNested, "Vector3"},
        {"bottom_scale", K::kFloat64},
        {"top_scale", K::kFloat64},
        {"color", K::kNested, "Color"}}},
      {"LinePrimitive",
       {{"type", K::kEnum, "LineType"},
        {"pose", K::kNested, "Pose"},
        {"thickness", K::kFloat64},
        {"scale_invariant", K::kBool},
        {"points", K::kNested, "Point3", true},
        {"color", K::kNested, "Color"},
        {"colors", K::kNested, "Color", true},
        {"indices", K::kUint32, nullptr, true}}},
      {"TriangleListPrimitive",
       {{"pose", K::kNested, "Pose"},
        {"points", K::kNested, "Point3", true},
        {"color", K::kNested, "Color"},
        {"colors", K::kNested, "Color", true},
        {"indices", K::kUint32, nullptr, true}}},
      {"TextPrimitive",
       {{"pose", K::kNested, "Pose"},
        {"billboard", K::kBool},
        {"font_size", K::kFloat64},
        {"scale_invariant", K::kBool},
        {"color", K::kNested, "Color"},
        {"text", K::kString}}},
      {"ModelPrimitive",
       {{"pose", K::kNested, "Pose"},
        {"scale", K::kNested, "Vector3"},
        {"color", K::kNested, "Color"},
        {"override_color", K::kBool},
        {"url", K::kString},
        {"media_type", K::kString},
        {"data", K::kBytes}}},
      {"SceneEntity",
       {{"timestamp", K::kTime},
        {"frame_id", K::kString},
        {"id", K::kString},
        {"lifetime", K::kDuration},
        {"frame_locked", K::kBool},
        {"metadata", K::kNested, "KeyValuePair", true},
        {"arrows", K::kNested, "ArrowPrimitive", true},
        {"cubes", K::kNested, "CubePrimitive", true},
        {"spheres", K::kNested, "SpherePrimitive", true},
        {"cylinders", K::kNested, "CylinderPrimitive", true},
        {"lines", K::kNested, "LinePrimitive", true},
        {"triangles", K::kNested, "TriangleListPrimitive", true},
        {"texts", K::kNested, "TextPrimitive", true},
        {"models", K::kNested, "ModelPrimitive", true}}},
      {"SceneUpdate",
       {{"deletions", K::kNested, "SceneEntityDeletion", true},
        {"entities", K::kNested, "SceneEntity", true}}},
  };
  return kMessages;
}

const std::map<std::string, std::vector<const char*>>& Enums() {
  static const std::map<std::string, std::vector<const char*>> kEnums = {
      {"NumericType",
       {"UNKNOWN", "UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32", "FLOAT64"}},
      {"SceneEntityDeletionType", {"MATCHING_ID", "ALL"}},
      {"LineType", {"LINE_STRIP", "LINE_LOOP", "LINE_LIST"}},
  };
  return kEnums;
}

Json MessageSchema(const std::string& name);

// The schema of one value of a field (an array's element when the field is an array).
Json ValueSchema(const Field& f) {
  switch (f.kind) {
    case Kind::kUint32:
      return {{"type", "integer"}, {"minimum", 0}};
    case Kind::kInt32:
      return {{"type", "integer"}};
    case Kind::kFloat64:
      return {{"type", "number"}};
    case Kind::kBool:
      return {{"type", "boolean"}};
    case Kind::kString:
      return {{"type", "string"}};
    case Kind::kBytes:
      return {{"type", "string"}, {"contentEncoding", "base64"}};
    case Kind::kTime:
    case Kind::kDuration: {
      const bool time = f.kind == Kind::kTime;
      Json sec = {{"type", "integer"}};
      if (time) sec["minimum"] = 0;
      return {{"type", "object"},
              {"title", time ? "time" : "duration"},
              {"properties",
               {{"sec", sec},
                {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}};
    }
    case Kind::kNested:
      return MessageSchema(f.type);
    case Kind::kEnum: {
      Json one_of = Json::array();
      const std::vector<const char*>& values = Enums().at(f.type);
      for (size_t i = 0; i < values.size(); ++i)
        one_of.push_back({{"title", values[i]}, {"const", i}});
      return {{"title", std::string("foxglove.") + f.type}, {"oneOf", one_of}};
    }
  }
  return {};
}

Json MessageSchema(const std::string& name) {
  const auto it = Messages().find(name);
  FIREFLEET_THROW_UNLESS(it != Messages().end(), "no Foxglove schema named ", name);
  Json properties = Json::object();
  Json required = Json::array();
  for (const Field& f : it->second) {
    properties[f.name] =
        f.array ? Json{{"type", "array"}, {"items", ValueSchema(f)}} : ValueSchema(f);
    required.push_back(f.name);
  }
  return {{"title", "foxglove." + name},
          {"type", "object"},
          {"properties", properties},
          {"required", required}};
}

Json Time(std::uint64_t ns) { return {{"sec", ns / 1'000'000'000}, {"nsec", ns % 1'000'000'000}}; }

// Pose: position, then the orientation quaternion: identity.
// A pose at (x, y, z) turned by `yaw_deg` about +z (an arrow points along its pose's +x).
Json Pose(double x, double y, double z, double yaw_deg = 0.0) {
  const double half = yaw_deg * M_PI / 360.0;
  return {{"position", {{"x", x}, {"y", y}, {"z", z}}},
          {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(half)}, {"w", std::cos(half)}}}};
}

Json Color(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}

std::vector<std::uint8_t> Bytes(const Json& j) {
  const std::string text = j.dump();
  return {text.begin(), text.end()};
}

// Colours of the cell states (healthy, on fire, burnt), RGBA.
constexpr std::array<std::array<std::uint8_t, 4>, 3> kStateColour = {{
    {{46, 139, 58, 255}}, {{240, 80, 20, 255}}, {{60, 52, 48, 255}}}};
constexpr std::array<std::uint8_t, 4> kUnknownColour = {255, 0, 255, 255};
constexpr int kUint8 = 1;  // NumericType.UINT8

}  // namespace

const std::string& JsonSchemaOf(const std::string& name) {
  static std::map<std::string, std::string> cache;  // filled once per name; read-only after
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, MessageSchema(name).dump()).first;
  return it->second;
}

const std::string& GridJsonSchema() { return JsonSchemaOf("Grid"); }
const std::string& SceneUpdateJsonSchema() { return JsonSchemaOf("SceneUpdate"); }

std::string Base64(const std::uint8_t* data, size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (size_t i = 0; i < size; i += 3) {
    const std::uint32_t n = (std::uint32_t{data[i]} << 16) |
                            (i + 1 < size ? std::uint32_t{data[i + 1]} << 8 : 0) |
                            (i + 2 < size ? std::uint32_t{data[i + 2]} : 0);
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(i + 1 < size ? kAlphabet[(n >> 6) & 63] : '=');
    out.push_back(i + 2 < size ? kAlphabet[n & 63] : '=');
  }
  return out;
}

std::vector<std::uint8_t> EncodeForestGrid(std::uint64_t stamp_ns, int height, int width,
                                           const std::vector<std::uint8_t>& cells) {
  std::vector<std::uint8_t> data(static_cast<size_t>(height) * width * kGridCellStride);
  for (int r = 0; r < height; ++r) {
    const int row = height - 1 - r;  // grid row r is forest row H-1-r (y = r + 1)
    for (int c = 0; c < width; ++c) {
      const size_t src = static_cast<size_t>(row) * width + c;
      const std::uint8_t state = src < cells.size() ? cells[src] : 0xFF;
      const auto& rgba = state < kStateColour.size() ? kStateColour[state] : kUnknownColour;
      std::uint8_t* cell = &data[(static_cast<size_t>(r) * width + c) * kGridCellStride];
      std::copy(rgba.begin(), rgba.end(), cell);
      cell[4] = state;
    }
  }
  Json fields = Json::array();
  const std::array<const char*, kGridCellStride> names = {"red", "green", "blue", "alpha", "state"};
  for (size_t i = 0; i < names.size(); ++i)
    fields.push_back({{"name", names[i]}, {"offset", i}, {"type", kUint8}});
  return Bytes({{"timestamp", Time(stamp_ns)},
                {"frame_id", kFrameId},
                // The grid's corner is the outer corner of the cell (row H-1, col 0): (0.5, 0.5).
                {"pose", Pose(0.5, 0.5, 0.0)},
                {"column_count", width},
                {"cell_size", {{"x", 1.0}, {"y", 1.0}}},
                {"row_stride", width * kGridCellStride},
                {"cell_stride", kGridCellStride},
                {"fields", fields},
                {"data", Base64(data.data(), data.size())}});
}

std::vector<std::uint8_t> EncodeSceneUpdate(std::uint64_t stamp_ns, const std::vector<SceneThing>& things) {
  Json entities = Json::array();
  for (const SceneThing& t : things) {
    Json cubes = Json::array(), spheres = Json::array(), texts = Json::array();
    Json arrows = Json::array();
    if (t.wind) {  // the wind, a dark blue arrow above the UAVs, one cell per m/s
      arrows.push_back({{"pose", Pose(t.x, t.y, 2.5, t.wind_direction_deg)},
                        {"shaft_length", std::max(0.5, t.wind_speed)},
                        {"shaft_diameter", 0.3},
                        {"head_length", 1.2},
                        {"head_diameter", 0.9},
                        {"color", Color(0.12, 0.12, 0.47, 1.0)}});
    } else if (t.station) {  // the station, a white block on the ground
      cubes.push_back({{"pose", Pose(t.x, t.y, 0.3)},
                       {"size", {{"x", 0.9}, {"y", 0.9}, {"z", 0.6}}},
                       {"color", Color(0.95, 0.95, 0.95, 1.0)}});
    } else {  // the UAV, a blue ball above the canopy
      spheres.push_back({{"pose", Pose(t.x, t.y, 1.0)},
                         {"size", {{"x", 0.7}, {"y", 0.7}, {"z", 0.7}}},
                         {"color", Color(0.15, 0.45, 1.0, 1.0)}});
    }
    if (!t.label.empty()) {
      texts.push_back({{"pose", Pose(t.x, t.y, 1.8)},
                       {"billboard", true},
                       {"font_size", 14.0},  // pixels (scale invariant)
                       {"scale_invariant", true},
                       {"color", Color(1.0, 1.0, 1.0, 1.0)},
                       {"text", t.label}});
    }
    entities.push_back({{"timestamp", Time(stamp_ns)},
                        {"frame_id", kFrameId},
                        {"id", t.id},
                        {"lifetime", {{"sec", 0}, {"nsec", 0}}},  // 0 = until replaced
                        {"frame_locked", false},
                        {"metadata", Json::array()},
                        {"arrows", arrows},
                        {"cubes", cubes},
                        {"spheres", spheres},
                        {"cylinders", Json::array()},
                        {"lines", Json::array()},
                        {"triangles", Json::array()},
                        {"texts", texts},
                        {"models", Json::array()}});
  }
  return Bytes({{"deletions", Json::array()}, {"entities", entities}});
}

}  // namespace firefleet::viz::foxglove

// Messages that Foxglove's panels draw, as JSON (message encoding "json") against JSON Schemas
// (schema encoding "jsonschema") of Foxglove's published schema set (npm @foxglove/schemas):
// the forest as a foxglove.Grid (a 3D-panel image of the lattice) and agents and station as a
// foxglove.SceneUpdate. JSON Schema is the one encoding of those schemas that Foxglove Studio
// 1.x, Lichtblick and current Foxglove all decode (docs/recordings.md). Both live in the frame
// "forest": the agent frame of SPEC §2 (x = col + 1, y = H - row, one cell = 1 m), z up. No
// DDS: plain data in, bytes out; tools/viz/dds/foxglove_view.h feeds them from recorded samples.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace firefleet::viz::foxglove {

// Schema names as Foxglove publishes them (foxglove.<Name>), their encodings, and the frame id.
inline constexpr const char* kGridSchema = "foxglove.Grid";
inline constexpr const char* kSceneUpdateSchema = "foxglove.SceneUpdate";
inline constexpr const char* kMessageEncoding = "json";
inline constexpr const char* kSchemaEncoding = "jsonschema";
inline constexpr const char* kFrameId = "forest";

// The JSON Schema text of a Foxglove message type, generated from one table of its fields (and
// of every type it nests), field for field as @foxglove/schemas defines them (tests/npm checks
// that); descriptions are left out. `name` is "Grid" or "SceneUpdate" (or any type they nest).
// Throws firefleet::Error for a type the table does not hold.
const std::string& JsonSchemaOf(const std::string& name);
const std::string& GridJsonSchema();
const std::string& SceneUpdateJsonSchema();

// Bytes per cell of the grid: red, green, blue, alpha (the colour Foxglove paints) and the cell
// state code (0 healthy, 1 on fire, 2 burnt) as the field "state".
inline constexpr int kGridCellStride = 5;

// A forest lattice as a Grid at `stamp_ns` (ns since the Unix epoch), as JSON text (its `data`
// in base64, as the schema says). `cells` is row-major with row 0 at the top (highest y), one
// state code per cell, as in ForestFrame; the grid's rows go the other way (row 0 at y = 0.5),
// as Grid's data does. Unknown codes are drawn magenta.
std::vector<std::uint8_t> EncodeForestGrid(std::uint64_t stamp_ns, int height, int width,
                                           const std::vector<std::uint8_t>& cells);

// One thing on the map: an agent (a sphere with its id above it) or the station (a cube).
struct SceneThing {
  std::string id;     // entity id, e.g. "agent_3" or "station" (a new update replaces it)
  double x = 0, y = 0;  // agent frame, cells
  bool station = false;
  std::string label;  // text drawn above it ("" = none)
  // The wind: an arrow from (x, y) pointing to `wind_direction_deg` (agent frame, 0 = +x,
  // counter-clockwise), `wind_speed` cells long (m/s), instead of a ball or a block.
  bool wind = false;
  double wind_speed = 0;
  double wind_direction_deg = 0;
};

// A SceneUpdate at `stamp_ns` adding or replacing `things`, as JSON text.
std::vector<std::uint8_t> EncodeSceneUpdate(std::uint64_t stamp_ns, const std::vector<SceneThing>& things);

// RFC 4648 base64 (with padding) of `data`: how JSON Schema's `contentEncoding: base64` carries
// bytes.
std::string Base64(const std::uint8_t* data, size_t size);

}  // namespace firefleet::viz::foxglove

#include "simulator/recorder/run_mcap.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <nlohmann/json.hpp>

#include "recording/idl_text.hpp"

namespace fleet::sim {

namespace {

constexpr double kScenePeriod = 0.1;  // [s] of simulation time between scene updates
constexpr double kPathStep = 0.25;    // [s] of trajectory time between the drawn path's points

// An omgidl schema: the IDL files a type needs, in include order, without preprocessor lines
// (the schema is one text; Foxglove's parser does not resolve #include).
std::string IdlOf(std::initializer_list<const char*> files) {
  std::string out;
  for (const char* text : files) {
    std::string file(text);
    std::size_t at = 0;
    while (at < file.size()) {
      const std::size_t end = std::min(file.find('\n', at), file.size());
      const std::string line = file.substr(at, end - at);
      if (line.rfind('#', 0) != 0) out += line + "\n";
      at = end + 1;
    }
  }
  return out;
}

std::uint64_t Nanoseconds(double t) { return t > 0.0 ? static_cast<std::uint64_t>(std::llround(t * 1e9)) : 0; }

template <class PubSub, class T>
void Serialize(PubSub& type, const T& sample, std::vector<unsigned char>& out) {
  auto* data = const_cast<T*>(&sample);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
  if (!type.serialize(data, &payload)) throw std::runtime_error("cannot serialize a sample for run.mcap");
  out.assign(payload.data, payload.data + payload.length);
}

nlohmann::json Time(double t) {
  const std::uint64_t ns = Nanoseconds(t);
  return {{"sec", ns / 1000000000ULL}, {"nsec", ns % 1000000000ULL}};
}
nlohmann::json Vec(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
nlohmann::json Pose(double x, double y, double z) {
  return {{"position", Vec(x, y, z)}, {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}};
}
nlohmann::json Color(std::uint16_t id, double alpha = 1.0) {
  static const double palette[][3] = {{0.12, 0.47, 0.71}, {1.0, 0.5, 0.05}, {0.17, 0.63, 0.17}, {0.84, 0.15, 0.16},
                                      {0.58, 0.4, 0.74},  {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.5, 0.5, 0.5}};
  const double* c = palette[(id + 7) % 8];
  return {{"r", c[0]}, {"g", c[1]}, {"b", c[2]}, {"a", alpha}};
}
nlohmann::json Entity(double t, const std::string& id) {
  nlohmann::json e = {{"timestamp", Time(t)}, {"frame_id", "world"}, {"id", id}, {"lifetime", Time(0.0)},
                      {"frame_locked", false}, {"metadata", nlohmann::json::array()}};
  for (const char* kind : {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}) {
    e[kind] = nlohmann::json::array();
  }
  return e;
}

// The part of foxglove.SceneUpdate this file writes, as JSON Schema (the schema's name is what
// Foxglove's 3D panel looks for).
constexpr const char* kSceneSchema = R"({
  "title": "foxglove.SceneUpdate", "type": "object",
  "properties": {
    "deletions": {"type": "array", "items": {"type": "object"}},
    "entities": {"type": "array", "items": {"type": "object", "properties": {
      "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
      "frame_id": {"type": "string"}, "id": {"type": "string"},
      "lifetime": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
      "frame_locked": {"type": "boolean"}, "metadata": {"type": "array"},
      "arrows": {"type": "array"}, "cubes": {"type": "array"}, "spheres": {"type": "array"},
      "cylinders": {"type": "array"}, "lines": {"type": "array"}, "triangles": {"type": "array"},
      "texts": {"type": "array"}, "models": {"type": "array"}}}}
  }
})";

constexpr const char* kEventSchema = R"({
  "title": "fleet.Event", "type": "object",
  "properties": {"t": {"type": "number"}, "source": {"type": "string"}, "event": {"type": "string"},
                 "detail": {"type": "string"}}
})";

}  // namespace

RunMcap::RunMcap(const std::filesystem::path& file, const mission::Mission& mission)
    : writer_(file, recording::McapWriter::Compression::kZstd, 1 << 20, "fleet_recorder") {
  if (mission.road) footprint_width_ = mission.road->footprint_width;
  const std::map<std::string, std::string> meta = {{"mission", mission.name}};
  const std::uint16_t truth = writer_.AddSchema(
      "fleet::SimTruth", "omgidl",
      IdlOf({recording::kIdl_common, recording::kIdl_status, recording::kIdl_world, recording::kIdl_lockstep}));
  const std::uint16_t event = writer_.AddSchema("fleet::Event", "omgidl",
                                                IdlOf({recording::kIdl_common, recording::kIdl_status}));
  const std::uint16_t trajectory = writer_.AddSchema("fleet::Trajectory", "omgidl",
                                                     IdlOf({recording::kIdl_common, recording::kIdl_trajectory}));
  truth_ = writer_.AddChannel(truth, "fleet/sim_truth", "cdr", meta);
  event_ = writer_.AddChannel(event, "fleet/event", "cdr", meta);
  trajectory_ = writer_.AddChannel(trajectory, "fleet/trajectory", "cdr", meta);
  replan_ = writer_.AddChannel(trajectory, "fleet/replan", "cdr", meta);
  scene_ = writer_.AddChannel(writer_.AddSchema("foxglove.SceneUpdate", "jsonschema", kSceneSchema), "/scene", "json",
                              meta);
  event_json_ = writer_.AddChannel(writer_.AddSchema("fleet.Event", "jsonschema", kEventSchema), "/events", "json", meta);
}

void RunMcap::Truth(const fleet::SimTruth& m) {
  if (m.states().empty()) return;
  const double t = m.states().front().t();
  Serialize(truth_type_, m, buffer_);
  writer_.Write(truth_, Nanoseconds(t), Nanoseconds(t), buffer_.data(), buffer_.size());
  last_t_ = std::max(last_t_, m.states().back().t());
  if (last_t_ - last_scene_ >= kScenePeriod - 1e-9) Scene(last_t_, m);
}

void RunMcap::Event(const fleet::Event& e) {
  const double t = e.t() >= 0.0 ? e.t() : last_t_;
  Serialize(event_type_, e, buffer_);
  writer_.Write(event_, Nanoseconds(t), Nanoseconds(t), buffer_.data(), buffer_.size());
  const std::string json = nlohmann::json{{"t", e.t()},
                                          {"source", e.source().to_string()},
                                          {"event", e.event().to_string()},
                                          {"detail", e.detail().to_string()}}
                               .dump();
  writer_.Write(event_json_, Nanoseconds(t), Nanoseconds(t), json.data(), json.size());
}

void RunMcap::Plan(const fleet::Trajectory& m, bool replan, const planner::Trajectory& trajectory) {
  Serialize(trajectory_type_, m, buffer_);
  writer_.Write(replan ? replan_ : trajectory_, Nanoseconds(last_t_), Nanoseconds(last_t_), buffer_.data(),
                buffer_.size());
  // The path drawn in the scene (a picture, sampled: the certified figures are elsewhere).
  std::vector<Eigen::Vector3d>& path = paths_[m.vehicle_id()];
  path.clear();
  if (trajectory.empty()) return;
  for (double s = 0.0; s < trajectory.duration(); s += kPathStep) path.push_back(trajectory.Evaluate(s).p_W);
  path.push_back(trajectory.Evaluate(trajectory.duration()).p_W);
  paths_changed_ = true;  // sent with the next scene update (an entity lasts until replaced)
  last_scene_ = -1e9;
}

void RunMcap::Scene(double t, const fleet::SimTruth& m) {
  last_scene_ = t;
  nlohmann::json entities = nlohmann::json::array();
  std::map<std::uint16_t, const fleet::TrueState*> newest;
  for (const fleet::TrueState& s : m.states()) newest[s.vehicle_id()] = &s;
  for (const auto& [id, s] : newest) {
    nlohmann::json e = Entity(t, "vehicle" + std::to_string(id));
    const auto& p = s->p_W();
    e["spheres"].push_back({{"pose", Pose(p.x(), p.y(), p.z())}, {"size", Vec(0.6, 0.6, 0.25)}, {"color", Color(id)}});
    e["texts"].push_back({{"pose", Pose(p.x(), p.y(), p.z() + 0.8)}, {"billboard", true}, {"font_size", 14.0},
                          {"scale_invariant", true}, {"color", Color(id)}, {"text", "UAV " + std::to_string(id)}});
    if (footprint_width_ > 0.0) {
      e["cylinders"].push_back({{"pose", Pose(p.x(), p.y(), ground_)},
                                {"size", Vec(footprint_width_, footprint_width_, 0.02)},
                                {"bottom_scale", 1.0}, {"top_scale", 1.0}, {"color", Color(id, 0.25)}});
    }
    entities.push_back(std::move(e));
  }
  for (const auto& [id, path] : paths_) {
    if (!paths_changed_ || path.size() < 2) continue;
    nlohmann::json e = Entity(t, "path" + std::to_string(id));
    nlohmann::json points = nlohmann::json::array();
    for (const Eigen::Vector3d& q : path) points.push_back(Vec(q.x(), q.y(), q.z()));
    e["lines"].push_back({{"type", 0}, {"pose", Pose(0, 0, 0)}, {"thickness", 0.1}, {"scale_invariant", false},
                          {"points", points}, {"color", Color(id, 0.8)}, {"colors", nlohmann::json::array()},
                          {"indices", nlohmann::json::array()}});
    entities.push_back(std::move(e));
  }
  // The obstacles present at the batch's last tick.
  std::map<std::uint16_t, const fleet::ObstacleTruth*> obstacles;
  for (const fleet::ObstacleTruth& o : m.obstacles()) obstacles[o.obstacle_id()] = &o;
  for (const auto& [id, o] : obstacles) {
    nlohmann::json e = Entity(t, "obstacle" + std::to_string(id));
    const auto& p = o->p_W();
    const double d = 2.0 * o->radius();
    e["spheres"].push_back({{"pose", Pose(p.x(), p.y(), p.z())}, {"size", Vec(d, d, d)},
                            {"color", {{"r", 0.85}, {"g", 0.1}, {"b", 0.1}, {"a", 0.7}}}});
    entities.push_back(std::move(e));
  }
  paths_changed_ = false;
  const std::string json = nlohmann::json{{"deletions", nlohmann::json::array()}, {"entities", entities}}.dump();
  writer_.Write(scene_, Nanoseconds(t), Nanoseconds(t), json.data(), json.size());
}

}  // namespace fleet::sim

#include "worlds/world_loader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <set>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "core/files.h"
#include "worlds/expression.h"
#include "worlds/yaml_fields.h"

namespace monofrontier::worlds {
namespace {

namespace fs = std::filesystem;
using yaml_fields::Bound;
using yaml_fields::FormatMetres;
using yaml_fields::FormatNumber;
using yaml_fields::MakeError;
using yaml_fields::MapFields;
using yaml_fields::Source;

// Limits that keep hostile files from exhausting memory or time.
constexpr size_t kMaxFileBytes = 16u << 20;  // 16 MiB of YAML text
constexpr size_t kMaxItems = 10000;           // per list or named map
constexpr size_t kMaxTotalPoints = 100000;    // wall points + floor polygon
// Two coordinates closer than this are the same point (metres).
constexpr double kSamePointTolerance = 1e-6;
// Slack when comparing an opening's extent to its segment (metres).
constexpr double kFitTolerance = 1e-9;
// Plan coordinates are building-sized: |x|, |y| <= 100 km.
// Physical limits of an indoor world (DESIGN §8.3): larger values are errors
// of the field, found before any geometry is built.
const Bound kCoordinate = Bound::Closed(-kMaxWorldCoordinate, kMaxWorldCoordinate);
const Bound kThickness = Bound::PositiveAtMost(kMaxThicknessM);
const Bound kSize = Bound::PositiveAtMost(kMaxSizeM);
const Bound kPropScale = Bound::PositiveAtMost(kMaxPropScale);
// Emitted light per channel, in the units of the light factor (1 = as
// bright as a white surface lit by an intensity-1 light at 1 m).
constexpr double kMaxEmission = 100.0;

const std::vector<std::string> kRootKeys = {
    "name",     "parameters", "materials", "walls", "doors", "windows", "desks",
    "props",    "lighting",   "floor",     "ceiling", "start", "poses",
    "skirting", "architrave"};
const std::vector<std::string> kMaterialKinds = {"painted", "tiles",   "wood",
                                                 "carpet",  "outdoor", "image"};

std::string Indexed(const std::string& list, size_t i) {
  return list + "[" + std::to_string(i) + "]";
}

// An opening's framed extent along its segment, for the overlap check.
struct OpeningExtent {
  std::string label;  // "doors[0]"
  int wall = 0;
  int segment = 0;
  double lo = 0.0;
  double hi = 0.0;
};

class Loader {
 public:
  Loader(std::string path, const WorldLoadOptions& options) : options_(options) {
    source_.path = std::move(path);
    const fs::path parent = fs::path(source_.path).parent_path();
    base_dir_ = parent;
  }

  Result<World> Load(const YAML::Node& root) {
    MF_RETURN_IF_ERROR(MapFields::Open(source_, root, "", kRootKeys, &root_));
    world_.source_path = source_.path;
    MF_RETURN_IF_ERROR(root_.String("name", &world_.name, /*required=*/true));
    if (world_.name.empty()) {
      return MakeError(source_, root_.MarkOf("name"), "name", "must not be empty");
    }
    MF_RETURN_IF_ERROR(ReadParameters());
    MF_RETURN_IF_ERROR(ReadMaterials());
    if (root_.Has("skirting")) {
      MF_RETURN_IF_ERROR(ReadSkirting(root_, "skirting", &default_skirting_));
    }
    if (root_.Has("architrave")) {
      MF_RETURN_IF_ERROR(ReadArchitrave(root_, "architrave", &default_architrave_));
    }
    MF_RETURN_IF_ERROR(ReadWalls());
    MF_RETURN_IF_ERROR(ReadDoors());
    MF_RETURN_IF_ERROR(ReadWindows());
    MF_RETURN_IF_ERROR(ReadDesks());
    MF_RETURN_IF_ERROR(ReadProps());
    MF_RETURN_IF_ERROR(ReadLighting());
    MF_RETURN_IF_ERROR(ReadFloor());
    MF_RETURN_IF_ERROR(ReadCeiling());
    MF_RETURN_IF_ERROR(ReadPoses());
    return std::move(world_);
  }

 private:
  // ---- parameters --------------------------------------------------------

  Status ReadParameters() {
    if (!root_.Has("parameters")) return ApplyOverrides({});
    MapFields params;
    MF_RETURN_IF_ERROR(
        MapFields::OpenNamed(source_, root_.Value("parameters"), "parameters", kMaxItems, &params));
    std::map<std::string, YAML::Mark> marks;
    for (const MapFields::Entry& entry : params.entries()) {
      const std::string path = params.Path(entry.key);
      if (!IsIdentifier(entry.key)) {
        return MakeError(source_, entry.key_node.Mark(), path,
                         "a parameter name must be a letter or '_' followed by letters, digits "
                         "or '_'");
      }
      MapFields fields;
      MF_RETURN_IF_ERROR(MapFields::Open(source_, entry.value, path, {"value", "min", "max"},
                                         &fields, entry.key_node.Mark()));
      if (!fields.Has("value")) return fields.Missing("value");
      Parameter parameter;
      parameter.name = entry.key;
      MF_RETURN_IF_ERROR(yaml_fields::ReadPlainNumber(source_, fields.Value("value"),
                                                      fields.Path("value"), &parameter.value));
      parameter.min = parameter.max = parameter.value;
      if (fields.Has("min")) {
        MF_RETURN_IF_ERROR(yaml_fields::ReadPlainNumber(source_, fields.Value("min"),
                                                        fields.Path("min"), &parameter.min));
      }
      if (fields.Has("max")) {
        MF_RETURN_IF_ERROR(yaml_fields::ReadPlainNumber(source_, fields.Value("max"),
                                                        fields.Path("max"), &parameter.max));
      }
      if (parameter.max < parameter.min) {
        return MakeError(source_, fields.MarkOf("max"), fields.Path("max"),
                         "must be >= min (" + FormatNumber(parameter.min) + "), got " +
                             FormatNumber(parameter.max));
      }
      const std::string violation = yaml_fields::BoundViolation(
          parameter.value, Bound::Closed(parameter.min, parameter.max));
      if (!violation.empty()) {
        return MakeError(source_, fields.MarkOf("value"), fields.Path("value"),
                         violation + " (min, max)");
      }
      marks[entry.key] = entry.key_node.Mark();
      world_.parameters.push_back(parameter);
    }
    return ApplyOverrides(marks);
  }

  Status ApplyOverrides(const std::map<std::string, YAML::Mark>& marks) {
    std::vector<std::string> names;
    for (const Parameter& parameter : world_.parameters) names.push_back(parameter.name);
    for (const auto& [name, value] : options_.parameter_overrides) {
      const std::string field = "parameter override '" + name + "'";
      // A plain reference: C++17 lambdas may not capture structured bindings (clang).
      const std::string& wanted = name;
      auto it = std::find_if(world_.parameters.begin(), world_.parameters.end(),
                             [&wanted](const Parameter& p) { return p.name == wanted; });
      if (it == world_.parameters.end()) {
        const std::string suggestion = DidYouMean(name, names);
        std::string hint;
        if (!suggestion.empty()) {
          hint = " (did you mean '" + suggestion + "'?)";
        } else if (names.empty()) {
          hint = " (the world has no parameters)";
        }
        return Error{source_.path + ": " + field + ": unknown parameter" + hint};
      }
      const YAML::Mark mark = marks.count(name) ? marks.at(name) : YAML::Mark::null_mark();
      if (!std::isfinite(value)) {
        return MakeError(source_, mark, field,
                         "must be a finite number, got " + FormatNumber(value));
      }
      const std::string violation =
          yaml_fields::BoundViolation(value, Bound::Closed(it->min, it->max));
      if (!violation.empty()) return MakeError(source_, mark, field, violation);
      it->value = value;
    }
    for (const Parameter& parameter : world_.parameters) {
      source_.variables[parameter.name] = parameter.value;
    }
    return Status::Ok();
  }

  // ---- materials ---------------------------------------------------------

  Status ReadMaterials() {
    if (!root_.Has("materials")) return Status::Ok();
    MapFields materials;
    MF_RETURN_IF_ERROR(MapFields::OpenNamed(source_, root_.Value("materials"), "materials",
                                            kMaxItems, &materials));
    for (const MapFields::Entry& entry : materials.entries()) {
      const std::string path = materials.Path(entry.key);
      MapFields fields;
      MF_RETURN_IF_ERROR(MapFields::Open(source_, entry.value, path,
                                         {"kind", "color", "color2", "scale", "contrast", "image",
                                          "emission", "specular", "shininess"},
                                         &fields, entry.key_node.Mark()));
      Material material;
      material.name = entry.key;
      int kind = 0;
      MF_RETURN_IF_ERROR(fields.Enum("kind", kMaterialKinds, &kind));
      material.kind = static_cast<Material::Kind>(kind);
      const Bound unit = Bound::Closed(0.0, 1.0);
      MF_RETURN_IF_ERROR(fields.Vec3("color", "[r, g, b]", &material.color, unit));
      MF_RETURN_IF_ERROR(fields.Vec3("color2", "[r, g, b]", &material.color2, unit));
      MF_RETURN_IF_ERROR(fields.Number("scale", &material.scale_m, Bound::Positive()));
      MF_RETURN_IF_ERROR(fields.Number("contrast", &material.contrast, unit));
      MF_RETURN_IF_ERROR(fields.Vec3("emission", "[r, g, b]", &material.emission,
                                     Bound::Closed(0.0, kMaxEmission)));
      MF_RETURN_IF_ERROR(fields.Number("specular", &material.specular, unit));
      MF_RETURN_IF_ERROR(
          fields.Number("shininess", &material.shininess, Bound::Closed(1.0, 1000.0)));
      if (material.kind == Material::Kind::kImage) {
        if (!fields.Has("image")) return fields.Missing("image", " for kind 'image'");
        MF_RETURN_IF_ERROR(ResolveFile(fields, "image", &material.image_path));
        material.image_where = yaml_fields::Position(source_, fields.MarkOf("image"));
      } else if (fields.Has("image")) {
        return MakeError(source_, fields.MarkOf("image"), fields.Path("image"),
                         "only allowed with kind 'image'");
      }
      world_.materials[entry.key] = material;
    }
    return Status::Ok();
  }

  // Reads an optional material reference; "" (absent) means the default.
  Status ReadMaterialRef(const MapFields& fields, const std::string& key, std::string* out) {
    if (!fields.Has(key) || fields.Value(key).IsNull()) return Status::Ok();
    std::string name;
    MF_RETURN_IF_ERROR(fields.String(key, &name));
    if (!name.empty() && world_.materials.count(name) == 0) {
      std::vector<std::string> names;
      for (const auto& [material_name, unused] : world_.materials) names.push_back(material_name);
      const std::string suggestion = DidYouMean(name, names);
      std::string hint;
      if (!suggestion.empty()) {
        hint = " (did you mean '" + suggestion + "'?)";
      } else if (names.empty()) {
        hint = " (no materials are defined)";
      }
      return MakeError(source_, fields.MarkOf(key), fields.Path(key),
                       "unknown material '" + name + "'" + hint);
    }
    *out = name;
    return Status::Ok();
  }

  // ---- architectural detail ------------------------------------------------

  // `key` of `parent` as a skirting map; keys it leaves out keep *out's
  // values (the world's default for a wall).
  Status ReadSkirting(const MapFields& parent, const std::string& key, Skirting* out) {
    MapFields fields;
    MF_RETURN_IF_ERROR(MapFields::Open(source_, parent.Value(key), parent.Path(key),
                                       {"height", "depth", "material"}, &fields,
                                       parent.MarkOf(key)));
    MF_RETURN_IF_ERROR(fields.Number("height", &out->height, Bound::Closed(0.0, 1.0)));
    MF_RETURN_IF_ERROR(fields.Number("depth", &out->depth, Bound::PositiveAtMost(0.2)));
    return ReadMaterialRef(fields, "material", &out->material);
  }

  Status ReadArchitrave(const MapFields& parent, const std::string& key, Architrave* out) {
    MapFields fields;
    MF_RETURN_IF_ERROR(MapFields::Open(source_, parent.Value(key), parent.Path(key),
                                       {"width", "depth", "material"}, &fields,
                                       parent.MarkOf(key)));
    MF_RETURN_IF_ERROR(fields.Number("width", &out->width, Bound::Closed(0.0, 0.5)));
    MF_RETURN_IF_ERROR(fields.Number("depth", &out->depth, Bound::PositiveAtMost(0.2)));
    return ReadMaterialRef(fields, "material", &out->material);
  }

  Status ReadFixture(const MapFields& parent, Light* light) {
    MapFields fields;
    MF_RETURN_IF_ERROR(MapFields::Open(source_, parent.Value("fixture"), parent.Path("fixture"),
                                       {"size", "depth", "material"}, &fields,
                                       parent.MarkOf("fixture")));
    MF_RETURN_IF_ERROR(
        fields.Vec2("size", &light->fixture_size, /*required=*/true, Bound::Closed(0.0, 5.0)));
    MF_RETURN_IF_ERROR(fields.Number("depth", &light->fixture_depth, Bound::PositiveAtMost(0.5)));
    return ReadMaterialRef(fields, "material", &light->fixture_material);
  }

  // A file path relative to the world file's directory; must exist.
  Status ResolveFile(const MapFields& fields, const std::string& key, std::string* out) {
    std::string text;
    MF_RETURN_IF_ERROR(fields.String(key, &text, /*required=*/true));
    if (text.empty()) {
      return MakeError(source_, fields.MarkOf(key), fields.Path(key), "must not be empty");
    }
    fs::path path(text);
    if (path.is_relative()) path = base_dir_ / path;
    std::error_code error;
    fs::path absolute = fs::absolute(path, error);
    if (error) absolute = path;
    absolute = absolute.lexically_normal();
    const fs::file_status status = fs::status(absolute, error);
    if (!fs::exists(status)) {
      return MakeError(source_, fields.MarkOf(key), fields.Path(key),
                       "file not found: " + absolute.string());
    }
    if (!fs::is_regular_file(status)) {
      return MakeError(source_, fields.MarkOf(key), fields.Path(key),
                       "not a regular file: " + absolute.string());
    }
    *out = absolute.string();
    return Status::Ok();
  }

  // ---- walls -------------------------------------------------------------

  Status ReadWalls() {
    if (!root_.Has("walls")) return Status::Ok();
    const YAML::Node& list = root_.Value("walls");
    MF_RETURN_IF_ERROR(yaml_fields::CheckList(source_, list, "walls", kMaxItems));
    std::map<std::string, size_t> names;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Indexed("walls", i);
      MapFields fields;
      MF_RETURN_IF_ERROR(MapFields::Open(
          source_, list[i], path,
          {"name", "points", "closed", "thickness", "height", "material", "skirting"}, &fields));
      Wall wall;
      wall.skirting = default_skirting_;
      wall.name = path;
      MF_RETURN_IF_ERROR(fields.String("name", &wall.name));
      if (wall.name.empty()) {
        return MakeError(source_, fields.MarkOf("name"), fields.Path("name"), "must not be empty");
      }
      if (names.count(wall.name)) {
        return MakeError(source_, fields.MarkOf("name"), fields.Path("name"),
                         "duplicate wall name '" + wall.name + "' (first at " +
                             Indexed("walls", names[wall.name]) + ")");
      }
      names[wall.name] = i;
      MF_RETURN_IF_ERROR(fields.Bool("closed", &wall.closed));
      if (!fields.Has("points")) return fields.Missing("points");
      MF_RETURN_IF_ERROR(ReadPolyline(fields, "points", &wall.points));
      const size_t min_points = wall.closed ? 3 : 2;
      if (wall.points.size() < min_points) {
        return MakeError(source_, fields.MarkOf("points"), fields.Path("points"),
                         std::string(wall.closed ? "a closed wall needs" : "must have") +
                             " at least " + std::to_string(min_points) + " points, got " +
                             std::to_string(wall.points.size()));
      }
      const YAML::Node& points = fields.Value("points");
      for (size_t k = 1; k <= wall.points.size(); ++k) {
        if (k == wall.points.size() && !wall.closed) break;
        const size_t here = k % wall.points.size();
        if ((wall.points[here] - wall.points[k - 1]).norm() < kSamePointTolerance) {
          const size_t reported = k == wall.points.size() ? k - 1 : k;
          const size_t other = k == wall.points.size() ? 0 : k - 1;
          return MakeError(source_, points[reported].Mark(),
                           fields.Path("points") + "[" + std::to_string(reported) + "]",
                           "zero-length segment (same as points[" + std::to_string(other) +
                               "])");
        }
      }
      MF_RETURN_IF_ERROR(fields.Number("thickness", &wall.thickness, kThickness));
      MF_RETURN_IF_ERROR(fields.Number("height", &wall.height, kSize));
      MF_RETURN_IF_ERROR(ReadMaterialRef(fields, "material", &wall.material));
      if (fields.Has("skirting")) MF_RETURN_IF_ERROR(ReadSkirting(fields, "skirting", &wall.skirting));
      world_.walls.push_back(wall);
    }
    return Status::Ok();
  }

  // Grows the world's bounding box by `p` (a wall or floor point, a desk
  // centre, a prop position); the point that first makes it wider or deeper
  // than kMaxWorldExtentM is the error.
  Status Extend(const Eigen::Vector2d& p, const YAML::Mark& mark, const std::string& path) {
    extent_lo_ = extent_lo_.cwiseMin(p);
    extent_hi_ = extent_hi_.cwiseMax(p);
    const Eigen::Vector2d size = extent_hi_ - extent_lo_;
    if (size.maxCoeff() > kMaxWorldExtentM) {
      return MakeError(source_, mark, path,
                       "the world would span " + FormatNumber(size.x()) + " x " +
                           FormatNumber(size.y()) + " m, more than the limit of " +
                           FormatNumber(kMaxWorldExtentM) + " m per side");
    }
    return Status::Ok();
  }

  // A list of [x, y] points, counted against the total point budget and
  // the world extent.
  Status ReadPolyline(const MapFields& fields, const std::string& key,
                      std::vector<Eigen::Vector2d>* out) {
    const YAML::Node& list = fields.Value(key);
    const std::string path = fields.Path(key);
    MF_RETURN_IF_ERROR(yaml_fields::CheckList(source_, list, path, kMaxItems));
    total_points_ += list.size();
    if (total_points_ > kMaxTotalPoints) {
      return MakeError(source_, list.Mark(), path,
                       "too many points in the world (limit " +
                           std::to_string(kMaxTotalPoints) + ")");
    }
    out->clear();
    for (size_t i = 0; i < list.size(); ++i) {
      Eigen::Vector2d point;
      MF_RETURN_IF_ERROR(
          yaml_fields::ReadVec2(source_, list[i], Indexed(path, i), &point, kCoordinate));
      MF_RETURN_IF_ERROR(Extend(point, list[i].Mark(), Indexed(path, i)));
      out->push_back(point);
    }
    return Status::Ok();
  }

  // ---- doors and windows -------------------------------------------------

  // Reads wall/segment/offset/width of an opening.
  Status ReadPlacement(const MapFields& fields, OpeningPlacement* at) {
    if (!fields.Has("wall")) return fields.Missing("wall");
    MF_RETURN_IF_ERROR(ReadWallRef(fields, &at->wall));
    const Wall& wall = world_.walls[at->wall];
    MF_RETURN_IF_ERROR(fields.Integer("segment", &at->segment));
    if (at->segment < 0 || at->segment >= wall.NumSegments()) {
      const int n = wall.NumSegments();
      return MakeError(source_, fields.MarkOf("segment"), fields.Path("segment"),
                       "must be in [0, " + std::to_string(n - 1) + "] for " +
                           Indexed("walls", at->wall) + " (" + std::to_string(n) +
                           (n == 1 ? " segment" : " segments") + "), got " +
                           std::to_string(at->segment));
    }
    MF_RETURN_IF_ERROR(fields.Number("offset", &at->offset, kCoordinate, /*required=*/true));
    MF_RETURN_IF_ERROR(fields.Number("width", &at->width, kSize));
    return Status::Ok();
  }

  // A wall by index (plain integer) or by name (any other string).
  Status ReadWallRef(const MapFields& fields, int* out) {
    const YAML::Node& node = fields.Value("wall");
    const std::string path = fields.Path("wall");
    const int count = static_cast<int>(world_.walls.size());
    if (!node.IsScalar()) {
      return MakeError(source_, node.Mark(), path,
                       "must be a wall name or index, got " + yaml_fields::Describe(node));
    }
    const std::string& text = node.Scalar();
    const bool plain = node.Tag() == "?";
    const bool is_index = plain && !text.empty() &&
                          text.find_first_not_of("0123456789") == std::string::npos;
    const bool is_negative = plain && text.size() > 1 && text[0] == '-' &&
                             text.find_first_not_of("0123456789", 1) == std::string::npos;
    if (is_index || is_negative) {
      const long index = text.size() > 9 ? -1 : std::stol(text);
      if (index < 0 || index >= count) {
        if (count == 0) {
          return MakeError(source_, node.Mark(), path,
                           "wall index " + text + " out of range: the world has no walls");
        }
        return MakeError(source_, node.Mark(), path,
                         "wall index " + text + " out of range [0, " + std::to_string(count - 1) +
                             "]");
      }
      *out = static_cast<int>(index);
      return Status::Ok();
    }
    std::vector<std::string> names;
    for (int i = 0; i < count; ++i) {
      if (world_.walls[i].name == text) {
        *out = i;
        return Status::Ok();
      }
      names.push_back(world_.walls[i].name);
    }
    const std::string suggestion = DidYouMean(text, names);
    return MakeError(source_, node.Mark(), path,
                     "unknown wall '" + text + "'" +
                         (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)"));
  }

  // Fit and overlap checks of an opening with frame width `frame`.
  Status CheckOpening(const MapFields& fields, const std::string& label,
                      const OpeningPlacement& at, double frame) {
    const Wall& wall = world_.walls[at.wall];
    const double length = SegmentLength(wall, at.segment);
    OpeningExtent extent{label, at.wall, at.segment, at.offset - at.width / 2.0 - frame,
                         at.offset + at.width / 2.0 + frame};
    if (extent.lo < -kFitTolerance || extent.hi > length + kFitTolerance) {
      return MakeError(source_, fields.mark(), label,
                       "opening [" + FormatMetres(extent.lo) + ", " + FormatMetres(extent.hi) +
                           "] m does not fit in " + Indexed("walls", at.wall) + " segment " +
                           std::to_string(at.segment) + " of length " + FormatMetres(length) +
                           " m");
    }
    for (const OpeningExtent& other : openings_) {
      if (other.wall == extent.wall && other.segment == extent.segment &&
          extent.lo < other.hi - kFitTolerance && other.lo < extent.hi - kFitTolerance) {
        return MakeError(source_, fields.mark(), label,
                         "overlaps " + other.label + " in " + Indexed("walls", at.wall) +
                             " segment " + std::to_string(at.segment));
      }
    }
    openings_.push_back(extent);
    return Status::Ok();
  }

  // Reads every item of the optional root list `key` as a map of `allowed`
  // keys: read(path, fields) with path "<key>[i]".
  template <typename ReadItem>
  Status ReadList(const char* key, const std::vector<std::string>& allowed, ReadItem read) {
    if (!root_.Has(key)) return Status::Ok();
    const YAML::Node& list = root_.Value(key);
    MF_RETURN_IF_ERROR(yaml_fields::CheckList(source_, list, key, kMaxItems));
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Indexed(key, i);
      MapFields fields;
      MF_RETURN_IF_ERROR(MapFields::Open(source_, list[i], path, allowed, &fields));
      MF_RETURN_IF_ERROR(read(path, fields));
    }
    return Status::Ok();
  }

  // An opening's top (`sum` names its terms) must fit under its wall.
  Status CheckTopFits(const MapFields& fields, const std::string& what, const std::string& sum,
                      double top, int wall_index) const {
    const Wall& wall = world_.walls[wall_index];
    if (top <= wall.height + kFitTolerance) return Status::Ok();
    return MakeError(source_, fields.MarkOf("height"), fields.Path("height"),
                     what + " top " + FormatMetres(top) + " m (" + sum + ") exceeds " +
                         Indexed("walls", wall_index) + " height " + FormatMetres(wall.height) +
                         " m");
  }

  Status ReadDoors() {
    return ReadList(
        "doors",
        {"name", "wall", "segment", "offset", "width", "height", "open_deg", "hinge", "swing",
         "leaf_thickness", "frame_width", "material", "frame_material", "architrave"},
        [this](const std::string& path, const MapFields& fields) -> Status {
          Door door;
          door.architrave = default_architrave_;
          door.name = path;
          MF_RETURN_IF_ERROR(fields.String("name", &door.name));
          MF_RETURN_IF_ERROR(ReadPlacement(fields, &door.at));
          MF_RETURN_IF_ERROR(fields.Number("height", &door.height, kSize));
          MF_RETURN_IF_ERROR(fields.Degrees("open_deg", &door.open, Bound::Closed(0.0, 180.0)));
          int hinge = 0;
          MF_RETURN_IF_ERROR(fields.Enum("hinge", {"start", "end"}, &hinge));
          door.hinge = static_cast<Door::Hinge>(hinge);
          int swing = 0;
          MF_RETURN_IF_ERROR(fields.Enum("swing", {"left", "right"}, &swing));
          door.swing = static_cast<Door::Swing>(swing);
          MF_RETURN_IF_ERROR(
              fields.Number("leaf_thickness", &door.leaf_thickness, kThickness));
          MF_RETURN_IF_ERROR(
              fields.Number("frame_width", &door.frame_width, Bound::Closed(0.0, kMaxThicknessM)));
          MF_RETURN_IF_ERROR(ReadMaterialRef(fields, "material", &door.material));
          MF_RETURN_IF_ERROR(ReadMaterialRef(fields, "frame_material", &door.frame_material));
          if (fields.Has("architrave")) {
            MF_RETURN_IF_ERROR(ReadArchitrave(fields, "architrave", &door.architrave));
          }
          MF_RETURN_IF_ERROR(CheckOpening(fields, path, door.at, door.frame_width));
          MF_RETURN_IF_ERROR(CheckTopFits(fields, "door", "height + frame_width",
                                          door.height + door.frame_width, door.at.wall));
          world_.doors.push_back(door);
          return Status::Ok();
        });
  }

  Status ReadWindows() {
    return ReadList(
        "windows",
        {"name", "wall", "segment", "offset", "width", "sill", "height", "frame_width",
         "backdrop_distance", "material", "frame_material"},
        [this](const std::string& path, const MapFields& fields) -> Status {
          Window window;
          window.name = path;
          MF_RETURN_IF_ERROR(fields.String("name", &window.name));
          MF_RETURN_IF_ERROR(ReadPlacement(fields, &window.at));
          MF_RETURN_IF_ERROR(fields.Number("sill", &window.sill, Bound::Closed(0.0, kMaxSizeM)));
          MF_RETURN_IF_ERROR(fields.Number("height", &window.height, kSize));
          MF_RETURN_IF_ERROR(
              fields.Number("frame_width", &window.frame_width, Bound::Closed(0.0, kMaxThicknessM)));
          MF_RETURN_IF_ERROR(
              fields.Number("backdrop_distance", &window.backdrop_distance, kSize));
          MF_RETURN_IF_ERROR(ReadMaterialRef(fields, "material", &window.material));
          MF_RETURN_IF_ERROR(ReadMaterialRef(fields, "frame_material", &window.frame_material));
          if (window.sill < window.frame_width) {
            return MakeError(source_, fields.MarkOf("sill"), fields.Path("sill"),
                             "must be >= frame_width (" + FormatNumber(window.frame_width) +
                                 "), got " + FormatNumber(window.sill));
          }
          MF_RETURN_IF_ERROR(CheckOpening(fields, path, window.at, window.frame_width));
          MF_RETURN_IF_ERROR(CheckTopFits(fields, "window", "sill + height + frame_width",
                                          window.sill + window.height + window.frame_width,
                                          window.at.wall));
          world_.windows.push_back(window);
          return Status::Ok();
        });
  }

  // ---- desks and props ---------------------------------------------------

  Status ReadDesks() {
    if (!root_.Has("desks")) return Status::Ok();
    const YAML::Node& list = root_.Value("desks");
    MF_RETURN_IF_ERROR(yaml_fields::CheckList(source_, list, "desks", kMaxItems));
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Indexed("desks", i);
      MapFields fields;
      MF_RETURN_IF_ERROR(MapFields::Open(source_, list[i], path,
                                         {"name", "center", "yaw_deg", "width", "depth", "height",
                                          "top_thickness", "style", "material"},
                                         &fields));
      Desk desk;
      desk.name = path;
      MF_RETURN_IF_ERROR(fields.String("name", &desk.name));
      MF_RETURN_IF_ERROR(fields.Vec2("center", &desk.center, /*required=*/true, kCoordinate));
      MF_RETURN_IF_ERROR(Extend(desk.center, fields.MarkOf("center"), fields.Path("center")));
      MF_RETURN_IF_ERROR(fields.Degrees("yaw_deg", &desk.yaw));
      MF_RETURN_IF_ERROR(fields.Number("width", &desk.width, kSize));
      MF_RETURN_IF_ERROR(fields.Number("depth", &desk.depth, kSize));
      MF_RETURN_IF_ERROR(fields.Number("height", &desk.height, kSize));
      MF_RETURN_IF_ERROR(fields.Number("top_thickness", &desk.top_thickness, kThickness));
      if (desk.top_thickness >= desk.height) {
        return MakeError(source_, fields.MarkOf("top_thickness"), fields.Path("top_thickness"),
                         "must be < height (" + FormatNumber(desk.height) + "), got " +
                             FormatNumber(desk.top_thickness));
      }
      int style = 0;
      MF_RETURN_IF_ERROR(fields.Enum("style", {"legs", "panels"}, &style));
      desk.style = static_cast<Desk::Style>(style);
      MF_RETURN_IF_ERROR(ReadMaterialRef(fields, "material", &desk.material));
      world_.desks.push_back(desk);
    }
    return Status::Ok();
  }

  Status ReadProps() {
    if (!root_.Has("props")) return Status::Ok();
    const YAML::Node& list = root_.Value("props");
    MF_RETURN_IF_ERROR(yaml_fields::CheckList(source_, list, "props", kMaxItems));
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Indexed("props", i);
      MapFields fields;
      MF_RETURN_IF_ERROR(MapFields::Open(
          source_, list[i], path,
          {"name", "mesh", "position", "yaw_deg", "scale", "z_up", "material"}, &fields));
      Prop prop;
      prop.name = path;
      MF_RETURN_IF_ERROR(fields.String("name", &prop.name));
      if (!fields.Has("mesh")) return fields.Missing("mesh");
      MF_RETURN_IF_ERROR(ResolveFile(fields, "mesh", &prop.mesh_path));
      prop.mesh_where = yaml_fields::Position(source_, fields.MarkOf("mesh"));
      MF_RETURN_IF_ERROR(fields.Vec3("position", "[x, y, z]", &prop.position, kCoordinate));
      MF_RETURN_IF_ERROR(
          Extend(prop.position.head<2>(), fields.MarkOf("position"), fields.Path("position")));
      MF_RETURN_IF_ERROR(fields.Degrees("yaw_deg", &prop.yaw));
      if (fields.Has("scale")) {
        const YAML::Node& scale = fields.Value("scale");
        if (scale.IsSequence()) {
          MF_RETURN_IF_ERROR(yaml_fields::ReadVec3(source_, scale, fields.Path("scale"),
                                                   "[sx, sy, sz]", &prop.scale, kPropScale));
        } else {
          double uniform = 1.0;
          MF_RETURN_IF_ERROR(fields.Number("scale", &uniform, kPropScale));
          prop.scale.setConstant(uniform);
        }
      }
      MF_RETURN_IF_ERROR(fields.Bool("z_up", &prop.z_up));
      MF_RETURN_IF_ERROR(ReadMaterialRef(fields, "material", &prop.material));
      world_.props.push_back(prop);
    }
    return Status::Ok();
  }

  // ---- lighting, floor, ceiling ------------------------------------------

  Status ReadLighting() {
    if (!root_.Has("lighting")) return Status::Ok();
    MapFields lighting;
    MF_RETURN_IF_ERROR(
        MapFields::Open(source_, root_.Value("lighting"), "lighting",
                        {"model", "ambient", "bounces", "lights"}, &lighting, root_.MarkOf("lighting")));
    int model = 0;
    MF_RETURN_IF_ERROR(lighting.Enum("model", {"vertex", "baked"}, &model));
    world_.lighting.model = static_cast<Lighting::Model>(model);
    MF_RETURN_IF_ERROR(
        lighting.Number("ambient", &world_.lighting.ambient, Bound::NonNegative()));
    MF_RETURN_IF_ERROR(lighting.Integer("bounces", &world_.lighting.bounces, false, 1, 16));
    if (!lighting.Has("lights")) return Status::Ok();
    const YAML::Node& list = lighting.Value("lights");
    const std::string list_path = lighting.Path("lights");
    MF_RETURN_IF_ERROR(yaml_fields::CheckList(source_, list, list_path, kMaxItems));
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Indexed(list_path, i);
      // The accepted keys depend on the type, so read it first.
      int type = 0;
      if (list[i].IsMap()) {
        for (auto it = list[i].begin(); it != list[i].end(); ++it) {
          if (it->first.IsScalar() && it->first.Scalar() == "type") {
            MF_RETURN_IF_ERROR(yaml_fields::ReadEnum(source_, it->second, path + ".type",
                                                     {"point", "directional"}, &type));
            break;
          }
        }
      }
      Light light;
      light.type = static_cast<Light::Type>(type);
      const bool point = light.type == Light::Type::kPoint;
      MapFields fields;
      MF_RETURN_IF_ERROR(MapFields::Open(
          source_, list[i], path,
          point ? std::vector<std::string>{"type", "position", "color", "intensity", "range",
                                           "radius", "fixture"}
                : std::vector<std::string>{"type", "direction", "color", "intensity"},
          &fields));
      MF_RETURN_IF_ERROR(fields.Vec3("color", "[r, g, b]", &light.color, Bound::NonNegative()));
      MF_RETURN_IF_ERROR(fields.Number("intensity", &light.intensity, Bound::NonNegative()));
      if (point) {
        MF_RETURN_IF_ERROR(fields.Vec3("position", "[x, y, z]", &light.position));
        MF_RETURN_IF_ERROR(fields.Number("range", &light.range, Bound::Positive()));
        MF_RETURN_IF_ERROR(fields.Number("radius", &light.radius, Bound::Closed(0.0, 2.0)));
        if (fields.Has("fixture")) MF_RETURN_IF_ERROR(ReadFixture(fields, &light));
      } else {
        MF_RETURN_IF_ERROR(fields.Vec3("direction", "[x, y, z]", &light.direction));
        if (light.direction.norm() < 1e-9) {
          return MakeError(source_, fields.MarkOf("direction"), fields.Path("direction"),
                           "must not be the zero vector");
        }
        light.direction.normalize();
      }
      world_.lighting.lights.push_back(light);
    }
    return Status::Ok();
  }

  Status ReadFloor() {
    MapFields floor;
    if (root_.Has("floor")) {
      MF_RETURN_IF_ERROR(MapFields::Open(source_, root_.Value("floor"), "floor",
                                         {"polygon", "material"}, &floor,
                                         root_.MarkOf("floor")));
      MF_RETURN_IF_ERROR(ReadMaterialRef(floor, "material", &world_.floor.material));
    }
    if (floor.Has("polygon")) {
      MF_RETURN_IF_ERROR(ReadPolyline(floor, "polygon", &world_.floor.polygon));
      const auto& polygon = world_.floor.polygon;
      if (polygon.size() < 3) {
        return MakeError(source_, floor.MarkOf("polygon"), floor.Path("polygon"),
                         "must have at least 3 points, got " + std::to_string(polygon.size()));
      }
      double twice_area = 0.0;
      for (size_t i = 0; i < polygon.size(); ++i) {
        const Eigen::Vector2d& a = polygon[i];
        const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
        twice_area += a.x() * b.y() - a.y() * b.x();
      }
      if (std::abs(twice_area) < 1e-9) {
        return MakeError(source_, floor.MarkOf("polygon"), floor.Path("polygon"),
                         "encloses no area");
      }
      return Status::Ok();
    }
    if (world_.walls.empty()) {
      if (!root_.Has("floor")) return root_.Missing("floor", " when there are no walls");
      return floor.Missing("polygon", " when there are no walls");
    }
    Eigen::Vector2d lo = world_.walls[0].points[0];
    Eigen::Vector2d hi = lo;
    for (const Wall& wall : world_.walls) {
      for (const Eigen::Vector2d& p : wall.points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    if (hi.x() - lo.x() < kSamePointTolerance || hi.y() - lo.y() < kSamePointTolerance) {
      return MakeError(source_, root_.MarkOf("walls"), "floor.polygon",
                       "the default (bounding box of all wall points) encloses no area; "
                       "give floor.polygon");
    }
    world_.floor.polygon = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
    return Status::Ok();
  }

  Status ReadCeiling() {
    world_.ceiling.height = 0.0;
    for (const Wall& wall : world_.walls) {
      world_.ceiling.height = std::max(world_.ceiling.height, wall.height);
    }
    if (world_.walls.empty()) world_.ceiling.height = Ceiling().height;
    if (!root_.Has("ceiling")) return Status::Ok();
    MapFields ceiling;
    MF_RETURN_IF_ERROR(MapFields::Open(source_, root_.Value("ceiling"), "ceiling",
                                       {"enabled", "height", "material"}, &ceiling,
                                       root_.MarkOf("ceiling")));
    MF_RETURN_IF_ERROR(ceiling.Bool("enabled", &world_.ceiling.enabled));
    MF_RETURN_IF_ERROR(ceiling.Number("height", &world_.ceiling.height, kSize));
    MF_RETURN_IF_ERROR(ReadMaterialRef(ceiling, "material", &world_.ceiling.material));
    return Status::Ok();
  }

  // ---- poses -------------------------------------------------------------

  Status ReadPose(const YAML::Node& node, const YAML::Mark& key_mark, const std::string& path,
                  Pose2* pose) {
    MapFields fields;
    MF_RETURN_IF_ERROR(
        MapFields::Open(source_, node, path, {"x", "y", "yaw_deg"}, &fields, key_mark));
    MF_RETURN_IF_ERROR(fields.Number("x", &pose->x, kCoordinate, /*required=*/true));
    MF_RETURN_IF_ERROR(fields.Number("y", &pose->y, kCoordinate, /*required=*/true));
    MF_RETURN_IF_ERROR(fields.Degrees("yaw_deg", &pose->yaw));
    if (!InsidePolygon(world_.floor.polygon, {pose->x, pose->y})) {
      return MakeError(source_, fields.mark(), path,
                       "(" + FormatMetres(pose->x) + ", " + FormatMetres(pose->y) +
                           ") is outside the floor polygon");
    }
    return Status::Ok();
  }

  static bool InsidePolygon(const std::vector<Eigen::Vector2d>& polygon,
                            const Eigen::Vector2d& p) {
    bool inside = false;
    for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
      const Eigen::Vector2d& a = polygon[i];
      const Eigen::Vector2d& b = polygon[j];
      if ((a.y() > p.y()) != (b.y() > p.y()) &&
          p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
        inside = !inside;
      }
    }
    return inside;
  }

  Status ReadPoses() {
    if (!root_.Has("start")) return root_.Missing("start");
    MF_RETURN_IF_ERROR(ReadPose(root_.Value("start"), root_.MarkOf("start"), "start", &world_.start));
    if (!root_.Has("poses")) return Status::Ok();
    MapFields poses;
    MF_RETURN_IF_ERROR(
        MapFields::OpenNamed(source_, root_.Value("poses"), "poses", kMaxItems, &poses));
    for (const MapFields::Entry& entry : poses.entries()) {
      if (entry.key == "start") {
        return MakeError(source_, entry.key_node.Mark(), poses.Path(entry.key),
                         "the name 'start' is reserved for the top-level start pose");
      }
      Pose2 pose;
      MF_RETURN_IF_ERROR(ReadPose(entry.value, entry.key_node.Mark(), poses.Path(entry.key), &pose));
      world_.poses[entry.key] = pose;
    }
    return Status::Ok();
  }

  const WorldLoadOptions& options_;
  Source source_;
  fs::path base_dir_;
  MapFields root_;
  World world_;
  std::vector<OpeningExtent> openings_;
  size_t total_points_ = 0;
  // Bounding box of the points given to Extend().
  Eigen::Vector2d extent_lo_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d extent_hi_ = -extent_lo_;
  Skirting default_skirting_;
  Architrave default_architrave_;
};

}  // namespace

Result<World> LoadWorldFromString(const std::string& yaml, const std::string& path,
                                  const WorldLoadOptions& options) {
  MF_ASSIGN_OR_RETURN(const YAML::Node root,
                      yaml_fields::ParseSingleDocument(
                          yaml, path, kMaxFileBytes,
                          "empty document (expected a map with at least 'name' and 'start')",
                          "more than one YAML document (a world file holds exactly one)"));
  try {
    return Loader(path, options).Load(root);
  } catch (const std::exception& e) {
    // The readers never convert through throwing yaml-cpp calls; this is a
    // last line of defence so a malformed file can never crash the caller.
    return Error{path + ": cannot read the world: " + e.what()};
  }
}

Result<World> LoadWorld(const std::string& path, const WorldLoadOptions& options) {
  MF_ASSIGN_OR_RETURN(const std::string text, ReadFile(path, kMaxFileBytes));
  return LoadWorldFromString(text, path, options);
}

}  // namespace monofrontier::worlds

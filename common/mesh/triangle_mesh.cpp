#include "mesh/triangle_mesh.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <unordered_map>

namespace fluidcast::embedded {
extern const unsigned char mesh_bunny[];
extern const std::size_t mesh_bunny_size;
}  // namespace fluidcast::embedded

namespace fluidcast::mesh {

MeshError::MeshError(std::string_view source, std::string_view problem)
    : std::runtime_error(std::string(source) + ": " + std::string(problem)) {}

namespace {

struct V3 {
  double x, y, z;
};
V3 d3(const Vec3f& v) { return {v.x, v.y, v.z}; }
V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double length(V3 a) { return std::sqrt(dot(a, a)); }

/// The largest mesh file read (a hostile or mistaken path must not exhaust memory).
constexpr std::size_t kMaxFileBytes = 256u << 20;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// Splits on spaces and tabs.
std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool parse_double(std::string_view s, double& out) {
  // std::from_chars for double is in GCC 12's library.
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

bool parse_long(std::string_view s, long long& out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

[[noreturn]] void fail_at(std::string_view source, std::size_t line, const std::string& problem) {
  throw MeshError(source, "line " + std::to_string(line) + ": " + problem);
}

}  // namespace

double TriangleMesh::area() const {
  double total = 0;
  for (const auto& t : triangles) {
    const V3 a = d3(vertices[t[0]]), b = d3(vertices[t[1]]), c = d3(vertices[t[2]]);
    total += 0.5 * length(cross(sub(b, a), sub(c, a)));
  }
  return total;
}

double TriangleMesh::signed_volume() const {
  double total = 0;
  for (const auto& t : triangles)
    total += dot(d3(vertices[t[0]]), cross(d3(vertices[t[1]]), d3(vertices[t[2]]))) / 6.0;
  return total;
}

Box3f TriangleMesh::bounds() const {
  if (vertices.empty()) return {{0, 0, 0}, {0, 0, 0}};
  Box3f box{vertices[0], vertices[0]};
  for (const auto& v : vertices) {
    box.min = {std::min(box.min.x, v.x), std::min(box.min.y, v.y), std::min(box.min.z, v.z)};
    box.max = {std::max(box.max.x, v.x), std::max(box.max.y, v.y), std::max(box.max.z, v.z)};
  }
  return box;
}

TriangleMesh parse_obj(std::string_view text, std::string_view source) {
  TriangleMesh mesh;
  std::size_t line_number = 0;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = trim(text.substr(0, end));
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    const auto w = words(line);
    if (w[0] == "v") {
      if (w.size() < 4 || w.size() > 5) fail_at(source, line_number, "a vertex needs x y z");
      double c[3];
      for (int k = 0; k < 3; ++k)
        if (!parse_double(w[1 + k], c[k])) fail_at(source, line_number, "not a number: " + std::string(w[1 + k]));
      mesh.vertices.push_back({static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])});
    } else if (w[0] == "f") {
      if (w.size() < 4) fail_at(source, line_number, "a face needs at least 3 vertices");
      std::vector<std::uint32_t> polygon;
      for (std::size_t k = 1; k < w.size(); ++k) {
        long long index = 0;
        if (!parse_long(w[k].substr(0, w[k].find('/')), index))
          fail_at(source, line_number, "not a vertex index: " + std::string(w[k]));
        const auto count = static_cast<long long>(mesh.vertices.size());
        // 1-based; negative counts back from the last vertex read.
        const long long resolved = index < 0 ? count + index : index - 1;
        if (index == 0 || resolved < 0 || resolved >= count)
          fail_at(source, line_number,
                  "vertex index " + std::to_string(index) + " is out of range (" + std::to_string(count) +
                      " vertices so far)");
        polygon.push_back(static_cast<std::uint32_t>(resolved));
      }
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
        mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
    // vt, vn, o, g, s, usemtl, mtllib, l, p: nothing an obstacle needs.
  }
  return mesh;
}

namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool ply_type(std::string_view name, PlyType& out) {
  static const std::pair<std::string_view, PlyType> names[] = {
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [n, t] : names)
    if (n == name) {
      out = t;
      return true;
    }
  return false;
}

std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::UInt8;
  PlyType type = PlyType::Float32;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

/// Reads the body's values one at a time, in the header's format.
class PlyReader {
 public:
  PlyReader(std::string_view body, int format, std::string_view source)
      : body_(body), format_(format), source_(source) {}

  double next(PlyType type) {
    if (format_ == 0) return next_ascii();
    const std::size_t n = ply_size(type);
    if (body_.size() - position_ < n) throw MeshError(source_, "the file ends inside its data");
    unsigned char raw[8];
    std::memcpy(raw, body_.data() + position_, n);
    position_ += n;
    const bool little = format_ == 1;
    if (little != (std::endian::native == std::endian::little)) std::reverse(raw, raw + n);
    switch (type) {
      case PlyType::Int8: return static_cast<std::int8_t>(raw[0]);
      case PlyType::UInt8: return raw[0];
      case PlyType::Int16: return read<std::int16_t>(raw);
      case PlyType::UInt16: return read<std::uint16_t>(raw);
      case PlyType::Int32: return read<std::int32_t>(raw);
      case PlyType::UInt32: return read<std::uint32_t>(raw);
      case PlyType::Float32: return read<float>(raw);
      case PlyType::Float64: return read<double>(raw);
    }
    return 0;
  }

  /// Bytes (binary) or characters (ascii) not yet read: bounds the counts a header may claim.
  [[nodiscard]] std::size_t left() const { return body_.size() - position_; }

 private:
  template <class T>
  static double read(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return static_cast<double>(value);
  }

  double next_ascii() {
    while (position_ < body_.size() && std::isspace(static_cast<unsigned char>(body_[position_]))) ++position_;
    const std::size_t start = position_;
    while (position_ < body_.size() && !std::isspace(static_cast<unsigned char>(body_[position_]))) ++position_;
    if (start == position_) throw MeshError(source_, "the file ends inside its data");
    double value = 0;
    const std::string_view token = body_.substr(start, position_ - start);
    if (!parse_double(token, value)) throw MeshError(source_, "not a number in the data: " + std::string(token));
    return value;
  }

  std::string_view body_;
  std::size_t position_ = 0;
  int format_;  // 0 ascii, 1 little endian, 2 big endian
  std::string_view source_;
};

}  // namespace

TriangleMesh parse_ply(std::string_view bytes, std::string_view source) {
  const std::size_t header_end = bytes.find("end_header");
  if (bytes.substr(0, 3) != "ply" || header_end == std::string_view::npos)
    throw MeshError(source, "not a PLY file (no 'ply' ... 'end_header' header)");
  std::size_t body_start = bytes.find('\n', header_end);
  body_start = body_start == std::string_view::npos ? bytes.size() : body_start + 1;
  std::string_view header = bytes.substr(0, header_end);
  int format = -1;
  std::vector<PlyElement> elements;
  std::size_t line_number = 0;
  while (!header.empty()) {
    const std::size_t end = header.find('\n');
    const auto w = words(header.substr(0, end));
    header.remove_prefix(end == std::string_view::npos ? header.size() : end + 1);
    ++line_number;
    if (w.empty() || w[0] == "ply" || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3) fail_at(source, line_number, "format needs a type and a version");
      if (w[1] == "ascii") format = 0;
      else if (w[1] == "binary_little_endian") format = 1;
      else if (w[1] == "binary_big_endian") format = 2;
      else fail_at(source, line_number, "unknown format " + std::string(w[1]));
    } else if (w[0] == "element") {
      long long count = 0;
      if (w.size() != 3 || !parse_long(w[2], count) || count < 0)
        fail_at(source, line_number, "an element needs a name and a count");
      elements.push_back({std::string(w[1]), static_cast<std::uint64_t>(count), {}});
    } else if (w[0] == "property") {
      if (elements.empty()) fail_at(source, line_number, "a property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        if (!ply_type(w[2], p.count_type) || !ply_type(w[3], p.type))
          fail_at(source, line_number, "unknown property type");
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!ply_type(w[1], p.type)) fail_at(source, line_number, "unknown property type " + std::string(w[1]));
        p.name = w[2];
      } else {
        fail_at(source, line_number, "a property needs a type and a name");
      }
      elements.back().properties.push_back(p);
    } else {
      fail_at(source, line_number, "unknown header line " + std::string(w[0]));
    }
  }
  if (format < 0) throw MeshError(source, "the header has no format line");
  PlyReader reader(bytes.substr(body_start), format, source);
  TriangleMesh mesh;
  bool have_vertices = false, have_faces = false;
  for (const auto& element : elements) {
    // Every instance takes at least one byte (binary) or two characters (ascii): a count beyond
    // that is a lie, refused before anything is allocated for it.
    const std::size_t least = format == 0 ? 2 : 1;
    if (element.count > reader.left() / least + 1)
      throw MeshError(source, "element " + element.name + " claims " + std::to_string(element.count) +
                                  " entries, more than the file holds");
    const bool is_vertex = element.name == "vertex", is_face = element.name == "face";
    int xyz[3] = {-1, -1, -1};
    int indices = -1;
    for (std::size_t k = 0; k < element.properties.size(); ++k) {
      const auto& p = element.properties[k];
      if (is_vertex && !p.list && (p.name == "x" || p.name == "y" || p.name == "z"))
        xyz[p.name[0] - 'x'] = static_cast<int>(k);
      if (is_face && p.list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        indices = static_cast<int>(k);
    }
    if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0))
      throw MeshError(source, "the vertex element lacks x, y or z");
    if (is_face && indices < 0) throw MeshError(source, "the face element lacks a vertex_indices list");
    have_vertices |= is_vertex;
    have_faces |= is_face;
    for (std::uint64_t e = 0; e < element.count; ++e) {
      double c[3] = {0, 0, 0};
      std::vector<std::uint32_t> polygon;
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const auto& p = element.properties[k];
        if (!p.list) {
          const double v = reader.next(p.type);
          for (int a = 0; a < 3; ++a)
            if (is_vertex && xyz[a] == static_cast<int>(k)) c[a] = v;
          continue;
        }
        const double n = reader.next(p.count_type);
        if (!(n >= 0) || n > 1024) throw MeshError(source, "a list of " + std::to_string(n) + " entries in " + element.name);
        for (int m = 0; m < static_cast<int>(n); ++m) {
          const double v = reader.next(p.type);
          if (!(is_face && indices == static_cast<int>(k))) continue;
          if (!(v >= 0) || v >= 4294967295.0)
            throw MeshError(source, "face " + std::to_string(e) + " has the vertex index " + std::to_string(v));
          polygon.push_back(static_cast<std::uint32_t>(v));
        }
      }
      if (is_vertex)
        mesh.vertices.push_back({static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])});
      if (is_face) {
        if (polygon.size() < 3) throw MeshError(source, "face " + std::to_string(e) + " has fewer than 3 vertices");
        for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
          mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
      }
    }
  }
  if (!have_vertices) throw MeshError(source, "no vertex element");
  if (!have_faces) throw MeshError(source, "no face element");
  return mesh;
}

TriangleMesh load_mesh_file(const std::string& path) {
  std::string extension;
  if (const auto dot = path.rfind('.'); dot != std::string::npos) extension = path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != "obj" && extension != "ply")
    throw MeshError(path, "not a mesh file this program reads (.obj or .ply)");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw MeshError(path, "cannot open the file");
  file.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(file.tellg(), 0));
  if (size > kMaxFileBytes) throw MeshError(path, "larger than 256 MiB");
  file.seekg(0);
  std::string bytes(size, '\0');
  file.read(bytes.data(), static_cast<std::streamsize>(size));
  if (!file) throw MeshError(path, "cannot read the file");
  return extension == "obj" ? parse_obj(bytes, path) : parse_ply(bytes, path);
}

const TriangleMesh* builtin_mesh(std::string_view name) {
  if (name != "bunny") return nullptr;
  static const TriangleMesh bunny = [] {
    const std::string_view text(reinterpret_cast<const char*>(embedded::mesh_bunny), embedded::mesh_bunny_size);
    auto mesh = parse_obj(text, "built-in mesh bunny");
    require_closed(mesh, "built-in mesh bunny");
    return mesh;
  }();
  return &bunny;
}

std::vector<std::string> builtin_mesh_names() { return {"bunny"}; }

void require_closed(TriangleMesh& mesh, std::string_view source) {
  if (mesh.triangles.empty()) throw MeshError(source, "has no triangles");
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const auto& p = mesh.vertices[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw MeshError(source, "vertex " + std::to_string(v) + " is not finite");
  }
  const auto n = static_cast<std::uint32_t>(mesh.vertices.size());
  // Directed edges a -> b, keyed a * 2^32 + b: a closed, consistently oriented surface runs every
  // edge once in each direction.
  std::unordered_map<std::uint64_t, std::uint32_t> directed;
  directed.reserve(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] >= n)
        throw MeshError(source, "triangle " + std::to_string(t) + " uses vertex " + std::to_string(tri[k]) +
                                    " of " + std::to_string(n));
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      throw MeshError(source, "triangle " + std::to_string(t) + " repeats a vertex");
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = (std::uint64_t{tri[k]} << 32) | tri[(k + 1) % 3];
      if (++directed[key] > 1)
        throw MeshError(source, "is not consistently oriented or not a manifold: the edge " + std::to_string(tri[k]) +
                                    "-" + std::to_string(tri[(k + 1) % 3]) + " runs the same way in two triangles");
    }
  }
  std::size_t open = 0;
  for (const auto& [key, count] : directed) {
    const std::uint64_t reverse = (key << 32) | (key >> 32);
    if (!directed.contains(reverse)) ++open;
  }
  if (open > 0)
    throw MeshError(source, "is not a closed surface: " + std::to_string(open) +
                                " edges belong to one triangle only (an obstacle must enclose a volume)");
  if (mesh.signed_volume() < 0)
    for (auto& tri : mesh.triangles) std::swap(tri[1], tri[2]);
}

TriangleMesh placed(const TriangleMesh& mesh, const Placement& placement) {
  constexpr double kDegree = std::numbers::pi / 180.0;
  const double ax = placement.rotation_degrees.x * kDegree, ay = placement.rotation_degrees.y * kDegree,
               az = placement.rotation_degrees.z * kDegree;
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) {
    double x = v.x * static_cast<double>(placement.scale.x), y = v.y * static_cast<double>(placement.scale.y),
           z = v.z * static_cast<double>(placement.scale.z);
    double t = y * std::cos(ax) - z * std::sin(ax);  // about x
    z = y * std::sin(ax) + z * std::cos(ax);
    y = t;
    t = x * std::cos(ay) + z * std::sin(ay);  // about y
    z = -x * std::sin(ay) + z * std::cos(ay);
    x = t;
    t = x * std::cos(az) - y * std::sin(az);  // about z
    y = x * std::sin(az) + y * std::cos(az);
    x = t;
    v = {static_cast<float>(x + placement.translation.x), static_cast<float>(y + placement.translation.y),
         static_cast<float>(z + placement.translation.z)};
  }
  if (placement.scale.x * placement.scale.y * placement.scale.z < 0)
    for (auto& tri : out.triangles) std::swap(tri[1], tri[2]);
  return out;
}

double winding_number(const TriangleMesh& mesh, const Vec3f& point) {
  const V3 p = d3(point);
  double total = 0;
  for (const auto& tri : mesh.triangles) {
    const V3 a = sub(d3(mesh.vertices[tri[0]]), p), b = sub(d3(mesh.vertices[tri[1]]), p),
             c = sub(d3(mesh.vertices[tri[2]]), p);
    const double la = length(a), lb = length(b), lc = length(c);
    // Van Oosterom & Strackee 1983: tan(Omega / 2) = [a b c] / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|).
    const double numerator = dot(a, cross(b, c));
    const double denominator = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * std::numbers::pi);
}

bool contains(const TriangleMesh& mesh, const Vec3f& p) {
  const Box3f box = mesh.bounds();
  if (p.x < box.min.x || p.y < box.min.y || p.z < box.min.z || p.x > box.max.x || p.y > box.max.y || p.z > box.max.z)
    return false;
  return winding_number(mesh, p) > 0.5;
}

InsideTest::InsideTest(const TriangleMesh& mesh) : mesh_(&mesh), bounds_(mesh.bounds()) {
  // About one triangle per bin: sqrt(T) bins a side over the shadow.
  const double side = std::max(1.0, std::sqrt(static_cast<double>(mesh.triangles.size())));
  nx_ = nz_ = static_cast<int>(side);
  cell_x_ = std::max((bounds_.max.x - bounds_.min.x) / static_cast<float>(nx_), 1e-12f);
  cell_z_ = std::max((bounds_.max.z - bounds_.min.z) / static_cast<float>(nz_), 1e-12f);
  const auto bin = [&](float v, float lo, float cell, int n) {
    return std::clamp(static_cast<int>(std::floor((v - lo) / cell)), 0, n - 1);
  };
  std::vector<std::vector<std::uint32_t>> bins(static_cast<std::size_t>(nx_ * nz_));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    float x0 = 1e30f, x1 = -1e30f, z0 = 1e30f, z1 = -1e30f;
    for (const auto v : tri) {
      x0 = std::min(x0, mesh.vertices[v].x);
      x1 = std::max(x1, mesh.vertices[v].x);
      z0 = std::min(z0, mesh.vertices[v].z);
      z1 = std::max(z1, mesh.vertices[v].z);
    }
    for (int k = bin(z0, bounds_.min.z, cell_z_, nz_); k <= bin(z1, bounds_.min.z, cell_z_, nz_); ++k)
      for (int i = bin(x0, bounds_.min.x, cell_x_, nx_); i <= bin(x1, bounds_.min.x, cell_x_, nx_); ++i)
        bins[static_cast<std::size_t>(k * nx_ + i)].push_back(static_cast<std::uint32_t>(t));
  }
  start_.push_back(0);
  for (const auto& b : bins) {
    triangles_.insert(triangles_.end(), b.begin(), b.end());
    start_.push_back(static_cast<std::uint32_t>(triangles_.size()));
  }
}

bool InsideTest::contains(const Vec3f& p) const {
  if (p.x < bounds_.min.x || p.y < bounds_.min.y || p.z < bounds_.min.z || p.x > bounds_.max.x ||
      p.y > bounds_.max.y || p.z > bounds_.max.z)
    return false;
  const int i = std::clamp(static_cast<int>(std::floor((p.x - bounds_.min.x) / cell_x_)), 0, nx_ - 1);
  const int k = std::clamp(static_cast<int>(std::floor((p.z - bounds_.min.z) / cell_z_)), 0, nz_ - 1);
  const auto b = static_cast<std::size_t>(k * nx_ + i);
  int crossings = 0;
  for (std::uint32_t s = start_[b]; s < start_[b + 1]; ++s) {
    const auto& tri = mesh_->triangles[triangles_[s]];
    const V3 a = d3(mesh_->vertices[tri[0]]), c1 = d3(mesh_->vertices[tri[1]]), c2 = d3(mesh_->vertices[tri[2]]);
    // Barycentric coordinates of (p.x, p.z) in the triangle's shadow.
    const double det = (c1.x - a.x) * (c2.z - a.z) - (c2.x - a.x) * (c1.z - a.z);
    if (std::abs(det) < 1e-30) continue;  // seen edge-on: the neighbours' faces count the crossing
    const double u = ((p.x - a.x) * (c2.z - a.z) - (c2.x - a.x) * (p.z - a.z)) / det;
    const double v = ((c1.x - a.x) * (p.z - a.z) - (p.x - a.x) * (c1.z - a.z)) / det;
    const double w = 1.0 - u - v;
    constexpr double kGraze = 1e-7;
    if (u < -kGraze || v < -kGraze || w < -kGraze) continue;
    if (u < kGraze || v < kGraze || w < kGraze) return winding_number(*mesh_, p) > 0.5;
    const double y = w * a.y + u * c1.y + v * c2.y;
    if (y > p.y) ++crossings;
  }
  return crossings % 2 == 1;
}

}  // namespace fluidcast::mesh

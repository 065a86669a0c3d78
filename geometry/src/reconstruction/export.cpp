#include "fires/geometry/reconstruction/export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/polyline_mesh_io.hpp"
#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/geometry/reconstruction/sharpness.hpp"

namespace fires::geometry {

namespace {

std::string extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void atomically(const std::string& path, const std::string& bytes) {
  try {
    write_text_atomically(path, bytes);
  } catch (const PolylineMeshFormatError& e) {
    throw MeshInputError(e.what());
  }
}

void append(std::string& s, const char* fmt, double a, double b, double c) {
  char buf[128];
  const int n = std::snprintf(buf, sizeof buf, fmt, a, b, c);
  s.append(buf, static_cast<std::size_t>(n));
}

template <class T>
void put(std::string& s, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));  // x86-64 and aarch64: little-endian already
  s.append(raw, sizeof(T));
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MeshInputError(path + ": cannot open the file (missing or unreadable).");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// One OBJ index ("7", "7/1/3", "-2") as 0-based, given the vertices read so far.
int obj_index(const std::string& token, int vertices, const std::string& where) {
  const std::string head = token.substr(0, token.find('/'));
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(head, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != head.size() || v == 0) throw MeshInputError(where + ": '" + token + "' is not a vertex index.");
  const long i = v > 0 ? v - 1 : vertices + v;
  if (i < 0 || i >= vertices) throw MeshInputError(where + ": vertex index " + token + " does not exist.");
  return static_cast<int>(i);
}

struct ObjFile {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::vector<int>> f;
  struct Line {
    std::vector<int> points;
    bool sharp = false;
  };
  std::vector<Line> l;
  std::vector<ControlMesh::Crease> creases;
  std::vector<ControlMesh::Corner> corners;
};

ObjFile parse_obj(const std::string& path) {
  const std::string text = read_all(path);
  ObjFile obj;
  std::istringstream in(text);
  std::string line, group;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = path + " line " + std::to_string(number);
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key) || key[0] == '#') continue;
    if (key == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw MeshInputError(where + ": a vertex needs three finite coordinates.");
      obj.v.emplace_back(x, y, z);
    } else if (key == "f" || key == "l") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) idx.push_back(obj_index(tok, static_cast<int>(obj.v.size()), where));
      if (key == "f") {
        if (idx.size() < 3) throw MeshInputError(where + ": a face needs three corners or more.");
        obj.f.push_back(std::move(idx));
      } else {
        if (idx.size() < 2) throw MeshInputError(where + ": a polyline needs two points or more.");
        obj.l.push_back({std::move(idx), group == "sharp_curves"});
      }
    } else if (key == "g") {
      ls >> group;
    } else if (key == "t") {
      std::string name, counts;
      ls >> name >> counts;
      if (name == "crease") {
        long a, b;
        double s;
        if (!(ls >> a >> b >> s) || a < 0 || b < 0 || !(s >= 0))
          throw MeshInputError(where + ": a crease tag reads 't crease 2/1/0 A B SHARPNESS' with 0-based A, B.");
        obj.creases.push_back({static_cast<int>(a), static_cast<int>(b), s});
      } else if (name == "corner") {
        long a;
        double s;
        if (!(ls >> a >> s) || a < 0 || !(s >= 0))
          throw MeshInputError(where + ": a corner tag reads 't corner 1/1/0 V SHARPNESS' with a 0-based V.");
        obj.corners.push_back({static_cast<int>(a), s});
      }
    }
  }
  return obj;
}

}  // namespace

void write_surface(const ControlMesh& surface, const std::string& path, const std::vector<double>& quality) {
  const std::string ext = extension(path);
  if (!quality.empty()) {
    if (quality.size() != surface.points.size())
      throw std::invalid_argument("write_surface: one quality value per vertex is needed");
    for (double q : quality)
      if (!std::isfinite(q)) throw std::invalid_argument("write_surface: a quality value is not finite");
  }
  std::string out;
  out.reserve(surface.points.size() * 60 + surface.face_vertices.size() * 10);
  if (ext == ".obj") {
    out += "# FIRES reconstructed surface\n";
    for (const auto& p : surface.points) append(out, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
    for (int f = 0; f < surface.num_faces(); ++f) {
      out += 'f';
      for (int v : surface.face(f)) out += ' ' + std::to_string(v + 1);
      out += '\n';
    }
  } else if (ext == ".off") {
    out += "OFF\n" + std::to_string(surface.points.size()) + " " + std::to_string(surface.num_faces()) + " 0\n";
    for (const auto& p : surface.points) append(out, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    for (int f = 0; f < surface.num_faces(); ++f) {
      out += std::to_string(surface.face_size(f));
      for (int v : surface.face(f)) out += ' ' + std::to_string(v);
      out += '\n';
    }
  } else if (ext == ".ply") {
    out += "ply\nformat binary_little_endian 1.0\ncomment FIRES reconstructed surface\n";
    out += "element vertex " + std::to_string(surface.points.size()) + "\n";
    out += "property double x\nproperty double y\nproperty double z\n";
    if (!quality.empty()) out += "property float quality\n";
    out += "element face " + std::to_string(surface.num_faces()) + "\n";
    out += "property list uchar int vertex_indices\nend_header\n";
    for (std::size_t i = 0; i < surface.points.size(); ++i) {
      for (int c = 0; c < 3; ++c) put(out, surface.points[i][c]);
      if (!quality.empty()) put(out, static_cast<float>(quality[i]));
    }
    for (int f = 0; f < surface.num_faces(); ++f) {
      if (surface.face_size(f) > 255) throw MeshInputError(path + ": a face has more than 255 corners (PLY limit).");
      put(out, static_cast<unsigned char>(surface.face_size(f)));
      for (int v : surface.face(f)) put(out, static_cast<std::int32_t>(v));
    }
  } else {
    throw MeshInputError(path + ": unsupported surface format '" + ext + "' (use .obj, .off or .ply).");
  }
  atomically(path, out);
}

std::string control_mesh_obj(const ControlMesh& mesh) {
  std::string out = "# FIRES control mesh with OpenSubdiv crease tags (0-based indices, sharpness 0..10)\n";
  for (const auto& p : mesh.points) append(out, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    out += 'f';
    for (int v : mesh.face(f)) out += ' ' + std::to_string(v + 1);
    out += '\n';
  }
  out += "t interpolateboundary 1/0/0 1\n";
  char buf[96];
  for (const auto& c : mesh.creases) {
    std::snprintf(buf, sizeof buf, "t crease 2/1/0 %d %d %.9g\n", c.a, c.b, c.sharpness);
    out += buf;
  }
  for (const auto& c : mesh.corners) {
    std::snprintf(buf, sizeof buf, "t corner 1/1/0 %d %.9g\n", c.vertex, c.sharpness);
    out += buf;
  }
  return out;
}

void write_control_mesh_obj(const ControlMesh& mesh, const std::string& path) {
  if (extension(path) != ".obj") throw MeshInputError(path + ": the control mesh is written as .obj.");
  atomically(path, control_mesh_obj(mesh));
}

ControlMesh read_control_mesh_obj(const std::string& path) {
  const ObjFile obj = parse_obj(path);
  ControlMesh m;
  for (const auto& p : obj.v) m.points.emplace_back(p.x(), p.y(), p.z());
  for (const auto& f : obj.f) m.add_face(std::span<const int>(f.data(), f.size()));
  m.creases = obj.creases;
  m.corners = obj.corners;
  check_control_mesh(m, path);
  return m;
}

PolylineMesh read_network_obj(const std::string& path) {
  const ObjFile obj = parse_obj(path);
  if (obj.f.empty())
    throw MeshInputError(path +
                         ": the network has no face (no 'f' line): a reconstruction needs closed loops of curves.");
  // Network vertices: those the faces use, renumbered in order of first use.
  std::map<int, int> corner;
  for (const auto& f : obj.f)
    for (int v : f) corner.emplace(v, static_cast<int>(corner.size()));
  ControlMesh cage;
  cage.points.resize(corner.size());
  for (const auto& [v, c] : corner) cage.points[c] = Vec3(obj.v[v].x(), obj.v[v].y(), obj.v[v].z());
  for (const auto& f : obj.f) {
    std::vector<int> loop;
    for (int v : f) loop.push_back(corner.at(v));
    cage.add_face(std::span<const int>(loop.data(), loop.size()));
  }
  check_control_mesh(cage, path);
  for (const auto& c : obj.creases) {
    if (!corner.count(c.a) || !corner.count(c.b))
      throw MeshInputError(path + ": a crease tag names a vertex no face uses.");
    cage.creases.push_back({corner.at(c.a), corner.at(c.b), c.sharpness});
  }
  check_control_mesh(cage, path);
  std::vector<EdgePolyline> polylines;
  for (const auto& l : obj.l) {
    const auto a = corner.find(l.points.front()), b = corner.find(l.points.back());
    if (a == corner.end() || b == corner.end())
      throw MeshInputError(path + ": a polyline ('l' line) does not start and end at face corners.");
    EdgePolyline p;
    p.a = a->second;
    p.b = b->second;
    for (int v : l.points) p.points.push_back(obj.v[v]);
    if (l.sharp) p.sharpness = 1.0f;
    polylines.push_back(std::move(p));
  }
  PolylineMesh net = network_from_cage(cage, polylines);
  const auto check = net.validate();
  if (!check.ok) throw MeshInputError(path + ": " + check.message);
  return net;
}

std::string network_obj(const PolylineMesh& network) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const auto& e : network.edges())
    if (!pairs.insert(std::minmax(e.vertices[0], e.vertices[1])).second)
      throw std::invalid_argument("network_obj: two edges join the same vertices (a glued border); use a session file");
  std::string out = polyline_mesh_obj(network);
  out += "g faces\n";
  for (std::size_t f = 0; f < network.n_faces(); ++f) {
    out += 'f';
    for (auto v : network.face_vertices(static_cast<FaceIndex>(f))) out += ' ' + std::to_string(v + 1);
    out += '\n';
  }
  return out;
}

}  // namespace fires::geometry

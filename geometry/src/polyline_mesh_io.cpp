// OBJ export of a curve network and atomic text writes.
#include "fires/geometry/polyline_mesh_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fires::geometry {

namespace fs = std::filesystem;

std::string polyline_mesh_obj(const PolylineMesh& mesh) {
  std::ostringstream out;
  out.precision(17);
  const auto s = mesh.stats();
  out << "# FIRES curve network (polyline mesh): " << s.vertices << " vertices, " << s.edges << " edges, " << s.faces
      << " faces, " << s.curves << " curves\n";
  out << "# the session file, not this OBJ, is the lossless format\n";
  for (const auto& v : mesh.vertices())
    out << "v " << v.position.x() << ' ' << v.position.y() << ' ' << v.position.z() << '\n';
  std::vector<std::vector<std::size_t>> lines(mesh.n_edges());
  std::size_t next = mesh.n_vertices() + 1;
  for (EdgeIndex e = 0; e < mesh.n_edges(); ++e) {
    const auto& ed = mesh.edge(e);
    const auto& pts = mesh.edge_polyline(e).points;
    lines[e].push_back(ed.vertices[0] + 1);
    for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
      out << "v " << pts[i].x() << ' ' << pts[i].y() << ' ' << pts[i].z() << '\n';
      lines[e].push_back(next++);
    }
    lines[e].push_back(ed.vertices[1] + 1);
  }
  for (int sharp = 0; sharp < 2; ++sharp) {
    bool header = false;
    for (EdgeIndex e = 0; e < mesh.n_edges(); ++e) {
      const auto& info = mesh.curve(mesh.edge(e).curve);
      if ((info.sharpness >= 0.5f) != (sharp == 1)) continue;
      if (!header) out << "g " << (sharp ? "sharp_curves" : "smooth_curves") << '\n', header = true;
      out << "# edge " << e << " curve " << mesh.edge(e).curve << " sharpness " << info.sharpness << '\n';
      out << 'l';
      for (auto i : lines[e]) out << ' ' << i;
      out << '\n';
    }
  }
  return out.str();
}

void write_text_atomically(const std::string& path, const std::string& text) {
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw PolylineMeshFormatError(path + ": the output folder '" + folder.string() + "' does not exist.");
  std::string tmpl = (folder / (target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0)
    throw PolylineMeshFormatError(path + ": cannot create a file in '" + folder.string() + "' (" +
                                  std::strerror(errno) + ").");
  bool ok = true;
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w <= 0) {
      if (w < 0 && errno == EINTR) continue;
      ok = false;
      break;
    }
    done += static_cast<std::size_t>(w);
  }
  ok = ok && ::fsync(fd) == 0;
  ::close(fd);
  if (ok) {
    fs::permissions(
        tmpl, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read, ec);
    fs::rename(tmpl, target, ec);
    ok = !ec;
  }
  if (!ok) {
    fs::remove(tmpl, ec);
    throw PolylineMeshFormatError(path + ": writing the file failed (" + std::strerror(errno) + ").");
  }
}

void write_polyline_mesh_obj(const PolylineMesh& mesh, const std::string& path) {
  write_text_atomically(path, polyline_mesh_obj(mesh));
}

}  // namespace fires::geometry

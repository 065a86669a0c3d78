// meshviz's document: the loaded mesh as immutable states (mesh, display data with the App. A
// fields, statistics), an undo/redo history of them, and the per-vertex Selection Info.
//
// A state is built completely (fields, statistics) by whoever makes it — a worker thread — and
// then swapped in by the UI thread, so the window never waits for the geometry library.
// The operators of the Selection Info (the Laplacian and gradient matrices) are assembled the
// first time a vertex of the state is inspected.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <Eigen/SparseCore>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fires/geometry/differential_operators.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/render/scene.hpp"

namespace fires::meshviz {

/// A file that cannot be shown. what() is one sentence naming the file and the problem;
/// report() the geometry library's full validation report when the content was the problem.
class LoadError : public std::runtime_error {
 public:
  LoadError(const std::string& sentence, std::string report)
      : std::runtime_error(sentence), report_(std::move(report)) {}
  const std::string& report() const { return report_; }

 private:
  std::string report_;
};

/// "The current operator" of App. A: per-vertex values (n × k, one row per vertex) for the
/// Operator mode (drawn as the row norm) and the Selection Info.
struct OperatorSpec {
  std::string name;
  std::function<Eigen::MatrixXd(const geometry::TriMesh&)> values;
};
/// L X with the cotangent Laplacian, geometric normalisation (eq. 1.19: ‖L X‖ = |H|).
OperatorSpec default_operator();

struct MeshStatistics {
  std::size_t vertices = 0, edges = 0, faces = 0;  ///< of the displayed polygons
  std::size_t triangles = 0;                       ///< of the triangle mesh the operators use
  long genus = -1;
  std::size_t boundary_loops = 0, boundary_edges = 0, components = 0;
  double mean_curvature_min = 0, mean_curvature_max = 0, mean_curvature_average = 0, mean_curvature_variance = 0;
};

using SparseRow = std::vector<std::pair<int, double>>;  ///< (column, value), columns ascending

struct VertexInfo {
  int vertex = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double mean_curvature = 0, gaussian_curvature = 0, area = 0;
  std::vector<int> faces, edges, vertices;  ///< neighbours in the triangle mesh, ascending ids
  SparseRow laplacian_row;                  ///< row of geometry::laplacian(mesh).matrix() (default options)
  SparseRow gradient_rows[3];               ///< rows of geometry::vertex_gradient(mesh): W^x, W^y, W^z
  std::string operator_name;
  Eigen::VectorXd operator_value;  ///< the operator's row at the vertex
};

class MeshState {
 public:
  /// Builds a state: `polygons` are the faces to display (empty: the mesh's triangles; they must
  /// use the mesh's vertices). Computes the display data, the fields and the statistics.
  MeshState(geometry::TriMesh mesh, std::vector<std::vector<int>> polygons, std::string description,
            const OperatorSpec& op);

  const geometry::TriMesh& mesh() const { return *mesh_; }
  /// Display faces (the file's polygons while the connectivity is the file's; else empty).
  const std::vector<std::vector<int>>& polygons() const { return *polygons_; }
  std::shared_ptr<const render::MeshData> display() const { return display_; }
  const MeshStatistics& statistics() const { return stats_; }
  const std::string& description() const { return description_; }
  const std::string& operator_name() const { return operator_name_; }
  /// Vertex ids are the file's vertex order (the soup's points). Assembles the operators on
  /// the first call (prepare_operators()).
  VertexInfo vertex_info(int vertex, const OperatorSpec& op) const;
  /// Assembles the Laplacian and gradient matrices and the curvatures of the Selection Info
  /// (once; thread-safe; about a second for a million triangles).
  void prepare_operators() const;
  bool operators_ready() const { return operators_->ready.load(); }
  /// A copy whose Operator field comes from `op` (the rest shared).
  std::shared_ptr<const MeshState> with_operator(const OperatorSpec& op) const;

 private:
  MeshState() = default;
  struct Operators {
    std::once_flag once;
    std::atomic<bool> ready{false};
    Eigen::SparseMatrix<double, Eigen::RowMajor> laplacian, wx, wy, wz;
    Eigen::VectorXd mean, gaussian, area;
    std::mutex mutex;  // guards values
    std::string values_name;
    Eigen::MatrixXd values;  // the last operator's values
  };
  std::shared_ptr<const geometry::TriMesh> mesh_;
  std::shared_ptr<const std::vector<std::vector<int>>> polygons_;
  std::shared_ptr<const render::MeshData> display_;
  MeshStatistics stats_;
  std::string description_, operator_name_;
  std::shared_ptr<Operators> operators_ = std::make_shared<Operators>();
};

struct LoadOptions {
  bool repair = false;
};
struct Loaded {
  std::shared_ptr<const MeshState> state;
  geometry::ValidationReport input;  ///< the file as read (after dropping unreferenced points)
  std::vector<std::string> notes;    ///< repair changes, warnings (boundaries, zero-area faces)
};
/// Reads and validates a mesh file (OBJ, OFF, PLY, STL) and builds its first state; points no
/// face refers to are dropped first (a note says so), like geometry::load_trimesh. Throws
/// LoadError: unreadable file (no report) or blocking validation problems (with the report).
Loaded load_mesh(const std::string& path, const OperatorSpec& op, const LoadOptions& options = {});

/// The history: the current state and bounded undo/redo stacks.
class Document {
 public:
  explicit Document(std::string path, std::shared_ptr<const MeshState> initial, std::size_t max_undo = 8);
  const std::string& path() const { return path_; }
  void set_path(std::string path) { path_ = std::move(path); }
  const std::shared_ptr<const MeshState>& state() const { return current_; }
  /// Makes `next` current; the previous one becomes undoable (redo history is cleared).
  void push(std::shared_ptr<const MeshState> next);
  /// Replaces the current state without history (e.g. another operator field).
  void replace_current(std::shared_ptr<const MeshState> same);
  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  /// Description of what undo/redo would revert/restore.
  std::string undo_label() const { return can_undo() ? current_->description() : ""; }
  std::string redo_label() const { return can_redo() ? redo_.back()->description() : ""; }
  bool undo();
  bool redo();
  std::uint64_t revision() const { return revision_; }

 private:
  std::string path_;
  std::shared_ptr<const MeshState> current_;
  std::vector<std::shared_ptr<const MeshState>> undo_, redo_;
  std::size_t max_undo_;
  std::uint64_t revision_ = 1;
};

}  // namespace fires::meshviz

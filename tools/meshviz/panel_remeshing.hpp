// Model tab > Remeshing: fires/geometry/remesh (thesis §2.2) with the parameters of RemeshOptions
// (those of `meshproc remesh` and the finer ones), run in the worker thread with progress,
// Cancel at the remesher's next pass boundary, and undo. Declared here (the other panels live in
// their .cpp alone) so that tests can set the parameters a user would type.
#pragma once

#include <string>
#include <vector>

#include "fires/geometry/remesh/remesh.hpp"
#include "panel.hpp"

namespace fires::meshviz {

class RemeshingPanel : public Panel {
 public:
  /// How the size is given: the default error (error_fraction of the diagonal), or one of the
  /// three options of RemeshOptions.
  enum class Size { Default, EdgeLength, Vertices, Error };
  struct Settings {
    geometry::RemeshOptions options;  ///< everything but the size fields and the hooks
    Size size = Size::Default;
    double edge_length = 0;  ///< mesh units; 0: the mesh's mean edge length
    int vertices = 5000;
    double error = 0;  ///< mesh units; 0: error_fraction of the diagonal
    bool pin = false;  ///< pin polyline vertices at `pin_fraction` (pin_tolerance_fraction)
    double pin_fraction = 1e-4;
  };
  Settings settings;

  void draw(App& app) override;
  bool run(App& app) override;

  /// The RemeshOptions a run uses for a mesh with mean edge length `mean_edge` (hooks unset).
  /// Throws std::invalid_argument for a non-positive size.
  geometry::RemeshOptions options_for(double mean_edge) const;
};

}  // namespace fires::meshviz

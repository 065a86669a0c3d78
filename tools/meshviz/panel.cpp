#include "panel.hpp"

#include <algorithm>

namespace fires::meshviz {

namespace {
std::vector<PanelEntry>& registry() {
  static std::vector<PanelEntry> entries;
  return entries;
}
}  // namespace

RegisterPanel::RegisterPanel(const char* name, int order, std::unique_ptr<Panel> (*make)()) {
  registry().push_back({name, order, make});
}

std::vector<PanelEntry> panel_entries() {
  auto all = registry();
  std::stable_sort(all.begin(), all.end(), [](const PanelEntry& a, const PanelEntry& b) { return a.order < b.order; });
  return all;
}

}  // namespace fires::meshviz

#include "fires/curve_smoother/curve_smoother.hpp"

#include <limits>

namespace fires::curve_smoother {

namespace {
const Params& validated(const Params& p) {
  p.validate();
  return p;
}
}  // namespace

CurveSmoother::CurveSmoother(const Params& p) : p_(validated(p)), rec_(p.smoother) {}

void CurveSmoother::on_event(Event e, std::uint8_t tool, std::int64_t t_ns) {
  switch (e) {
    case Event::StrokeBegin: rec_.begin(t_ns, tool_ != 0 ? tool_ : std::uint8_t{1}); break;
    case Event::StrokeEnd: rec_.end(t_ns); break;
    case Event::SharpCorner: rec_.mark_sharp(); break;
    case Event::ToolSelected: tool_ = tool; break;
    case Event::Disconnected: rec_.end(t_ns); break;
    default: break;  // ButtonsChanged, Connected and any newer kind
  }
}

bool CurveSmoother::on_pose(const PoseSample& s) { return rec_.add(s) && p_.preview; }

std::vector<Finished> CurveSmoother::flush(std::int64_t now_ns) { return finish(rec_.take_finished(now_ns)); }

std::vector<Finished> CurveSmoother::stop(std::int64_t now_ns) {
  rec_.end(now_ns);
  return finish(rec_.take_finished(std::numeric_limits<std::int64_t>::max()));
}

std::vector<Finished> CurveSmoother::finish(std::vector<RawStroke> strokes) const {
  std::vector<Finished> out;
  for (auto& s : strokes) {
    Finished f;
    f.curve = finalize(s, p_.smoother, &f.dropped);
    f.stroke = std::move(s);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace fires::curve_smoother

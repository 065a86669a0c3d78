#include "fires/pen_driver/imu_convert.hpp"

#include <stdexcept>

namespace fires::pen_driver {

AxisMap AxisMap::parse(const std::string& text) {
  const auto bad = [&] {
    return std::invalid_argument("axis map '" + text + "' must be three signed distinct axes such as +x+y+z or -y+x+z");
  };
  if (text.size() != 6) throw bad();
  AxisMap m;
  bool used[3] = {false, false, false};
  for (std::size_t i = 0; i < 3; ++i) {
    const char s = text[2 * i], a = text[2 * i + 1];
    if ((s != '+' && s != '-') || a < 'x' || a > 'z' || used[a - 'x']) throw bad();
    used[a - 'x'] = true;
    m.index[i] = a - 'x';
    m.sign[i] = s == '+' ? 1 : -1;
  }
  return m;
}

}  // namespace fires::pen_driver

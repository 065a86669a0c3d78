// Asking an executable for its interface (see describe.hpp).
#include "fires/launch/describe.hpp"

#include <sstream>

#include "fires/launch/process.hpp"

namespace fires::launch {

namespace {
std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? " " : "") + v[i];
  return out;
}
}  // namespace

std::optional<runtime::NodeInterface> describe_executable(const std::string& exe, const std::vector<std::string>& args,
                                                          graph_file::Diagnostics& diag) {
  std::vector<std::string> argv{exe};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--describe");
  const std::string shown = "'" + join(argv) + "'";
  const auto r = run_capture(argv, 5.0);
  if (r.timed_out) {
    diag.error({}, shown + " did not answer within 5 s");
    return std::nullopt;
  }
  if (r.exit_code() != 0) {
    std::string first = r.err.substr(0, r.err.find('\n'));
    diag.error({}, shown + " " + describe_status(r.status) + (first.empty() ? "" : ": " + first));
    return std::nullopt;
  }
  // The description is the last non-empty stdout line.
  std::string line, last;
  std::istringstream ss(r.out);
  while (std::getline(ss, line))
    if (!line.empty()) last = line;
  try {
    return runtime::NodeInterface::from_json(last);
  } catch (const std::exception& e) {
    diag.error({}, "'" + exe + "' is not a FIRES node (" + e.what() + ")");
    return std::nullopt;
  }
}

}  // namespace fires::launch

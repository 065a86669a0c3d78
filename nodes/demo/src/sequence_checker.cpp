#include "fires/demo/sequence_checker.hpp"

#include <sstream>

namespace fires::demo {

std::string SequenceChecker::json() const {
  std::ostringstream os;
  os << "{\"received\":" << received_ << ",\"first_expected\":" << first_ << ",\"next\":" << next_
     << ",\"missing\":" << missing_ << ",\"gaps\":" << gaps_ << ",\"out_of_order\":" << out_of_order_
     << ",\"complete\":" << (complete() ? "true" : "false") << "}";
  return os.str();
}

}  // namespace fires::demo

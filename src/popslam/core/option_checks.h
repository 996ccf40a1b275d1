#pragma once
// Range checks of several options at once that still name the one that broke
// ("edge selection: close_px must be finite and >= 0 (got -1)"): the message
// then names the key, and check_options_from() finds its line in the file.
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>

#include "popslam/core/error.h"

namespace popslam {

/// Throws Error("<where>: <name> must be <rule> (got <value>)") for the first
/// value for which ok(value) is false (NaN must fail ok: write x >= 0, not !(x < 0)).
template <class Ok>
void require_each(const char* where, std::initializer_list<std::pair<const char*, double>> values, Ok ok,
                  const char* rule) {
  for (const auto& [name, value] : values)
    if (!ok(value)) {
      std::ostringstream os;
      os << where << ": " << name << " must be " << rule << " (got " << value << ")";
      throw Error(os.str());
    }
}

}  // namespace popslam

// Every problem with a store: a missing or damaged file, a record that does not
// decode, a node that is not there. The message names the file and the place.
#pragma once
#include <stdexcept>

namespace boxwood {

struct StoreError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace boxwood

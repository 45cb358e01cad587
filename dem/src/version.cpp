#include "dem/version.hpp"

#include "dem/source_revision.hpp"

#ifndef HOPPER_VERSION
#error "HOPPER_VERSION must be defined by the build"
#endif

namespace dem {

const char* solver_version() {
  return HOPPER_VERSION;
}

const char* source_revision() {
  return HOPPER_SOURCE_REVISION;
}

const char* version_line() {
  return HOPPER_VERSION " (source " HOPPER_SOURCE_REVISION ")";
}

}  // namespace dem

// The build's identity: what checkpoints and cached results are keyed by, what `--version` prints
// and what every run summary carries.
#pragma once

namespace dem {

// The project's version ("0.3.0"): checkpoints and reused results are keyed by it.
const char* solver_version();
// `git describe --always --dirty` of the tree this was built from ("unknown" outside a git clone),
// refreshed at every build.
const char* source_revision();
// "VERSION (source REVISION)", for --version.
const char* version_line();

}  // namespace dem

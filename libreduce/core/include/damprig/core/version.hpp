// damprig's version and the git commit it was configured from, for provenance in result files.
#pragma once

namespace damprig {
// Semantic version of the toolkit, e.g. "0.1.0".
const char* version();
// Full git commit hash at configure time, or "unknown" outside a git checkout.
const char* git_commit();
}  // namespace damprig

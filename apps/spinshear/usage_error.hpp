#pragma once
// A mistake in what the user typed: an option's value, a missing option, a file that is not what
// the option needs. main prints "spinshear: " and what() (which names the option and what to
// give instead) and exits 2, as for every usage error (docs/slurm.md, exit statuses).
#include <stdexcept>

namespace spinshear::apps {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace spinshear::apps

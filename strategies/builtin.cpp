// The one list of built-in strategies. Adding a strategy: write its file (with a
// `register_*` function calling Registry::add), declare that function in builtin.hpp and call
// it here.
#include "strategies/builtin.hpp"

namespace pingpong::strategies {

void register_builtin_strategies(Registry& registry) {
  detail::register_random(registry);
  detail::register_corner(registry);
  detail::register_spin_heavy(registry);
}

}  // namespace pingpong::strategies

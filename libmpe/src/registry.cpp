#include "mpe/registry.hpp"

namespace mpe {

void ensure_builtin_plugins() {
  static std::once_flag once;
  std::call_once(once, [] { register_builtin_plugins(); });
}

}  // namespace mpe

#pragma once
// The numbered schema migrations (server/store/migrations/NNN_name.sql), compiled into the
// server by server/CMakeLists.txt and applied in order by migrate().
#include <string>
#include <vector>

namespace wb::store {
struct Migration {
  int version;
  std::string name;
  std::string sql;
};
const std::vector<Migration> &migrations(); // sorted by version (generated source)
} // namespace wb::store

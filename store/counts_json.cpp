#include "store/counts_json.h"

namespace boxwood {

using nlohmann::json;

json counts_to_json(const NodeCounts& c) {
  return {{"stored", c.stored},
          {"terminal_stored", c.terminal_stored},
          {"terminal_instanced", c.terminal_instanced},
          {"edges", c.edges},
          {"bytes", c.bytes},
          {"depth", c.depth},
          {"merged", c.merged}};
}

NodeCounts counts_from_json(const json& j) {
  NodeCounts c;
  c.stored = j.at("stored").get<uint64_t>();
  c.terminal_stored = j.at("terminal_stored").get<uint64_t>();
  c.terminal_instanced = j.at("terminal_instanced").get<uint64_t>();
  c.edges = j.at("edges").get<uint64_t>();
  c.bytes = j.at("bytes").get<uint64_t>();
  c.depth = j.at("depth").get<int>();
  c.merged = j.at("merged").get<uint64_t>();
  return c;
}

}  // namespace boxwood

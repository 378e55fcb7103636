#include "service/routes_editor.h"

#include "core/terminal.h"
#include "service/http_util.h"
#include "service/store_copy_edit.h"
#include "store/store_error.h"

namespace boxwood {

using nlohmann::json;

namespace {

json vec_json(Vec3 v) {
  return json::array({v.x, v.y, v.z});
}

json affine_json(const Affine& a) {
  json out = json::array();
  for (const auto& row : a.m)
    for (double v : row) out.push_back(v);
  return out;
}

json summary_json(const Summary& s) {
  return {{"normal", vec_json(s.normal)}, {"albedo", vec_json(s.albedo)}, {"coverage", s.coverage}};
}

const char* kind_name(NodeKind k) {
  return k == NodeKind::Interior ? "interior" : k == NodeKind::Terminal ? "terminal" : "deferred";
}

json node_json(NodeId id, const Node& n) {
  json edges = json::array();
  for (size_t i = 0; i < n.children.size(); ++i)
    edges.push_back({{"index", i},
                     {"child", n.children.id(i)},
                     {"to_child", affine_json(n.children.to_child(i))},
                     {"child_half", vec_json(n.children.half(i))}});
  json j = {{"id", id},
            {"kind", kind_name(n.kind)},
            {"half", vec_json(n.half)},
            {"summary", summary_json(n.summary)},
            {"edges", edges}};
  if (n.kind == NodeKind::Terminal) {
    j["terminal"] = terminal_kind_name(n.terminal);
    j["normal"] = vec_json(n.normal);
    j["material"] = n.material;
    j["bounds"] = n.bounds.size();
    if (n.terminal == TerminalKind::FaceArray) j["faces"] = n.faces.size();
  }
  if (n.kind == NodeKind::Deferred) {
    j["expander"] = n.expander;
    j["params"] = n.params.size();
  }
  return j;
}

// Reading ------------------------------------------------------------------

NodeId node_id(const std::string& text, const Scene& scene) {
  return text == "root" ? scene.root.child : static_cast<NodeId>(parse_index(text, "node id"));
}

void get_root(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  auto served = st.scenes.find(req.matches[1]);
  if (!served) throw HttpError(404, "no scene '" + std::string(req.matches[1]) + "'");
  const Scene& s = *served->scene;
  send_json(res, 200,
            {{"generation", s.generation},
             {"editable", st.editable(*served)},
             {"root",
              {{"child", s.root.child},
               {"to_child", affine_json(s.root.to_child)},
               {"child_half", vec_json(s.root.child_half)}}}});
}

void get_node(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  auto served = st.scenes.find(req.matches[1]);
  if (!served) throw HttpError(404, "no scene '" + std::string(req.matches[1]) + "'");
  const Scene& s = *served->scene;
  NodeId id = node_id(req.matches[2], s);
  NodePtr n;
  try {
    n = s.nodes->get(id);
  } catch (const std::exception&) {
    throw HttpError(404, "scene '" + served->name + "' has no node " + std::string(req.matches[2]));
  }
  // A deleted node's slot (store_edit.h) is no node.
  if (n->kind == NodeKind::Interior && n->children.empty())
    throw HttpError(404, "scene '" + served->name + "' has no node " + std::string(req.matches[2]));
  json j = node_json(id, *n);
  j["generation"] = s.generation;
  send_json(res, 200, j);
}

// Bodies -------------------------------------------------------------------

json parse_body(const httplib::Request& req) {
  if (req.body.empty()) throw HttpError(400, "the request needs a JSON object body");
  json j = json::parse(req.body, nullptr, false);
  if (j.is_discarded()) throw HttpError(400, "malformed JSON body");
  if (!j.is_object()) throw HttpError(400, "the body must be a JSON object");
  return j;
}

void only_keys(const json& j, std::initializer_list<const char*> keys) {
  for (const auto& [k, v] : j.items()) {
    bool known = false;
    for (const char* key : keys) known = known || k == key;
    if (!known) throw HttpError(400, "unknown key '" + k + "'");
  }
}

double finite(const json& v, const std::string& what) {
  if (!v.is_number()) throw HttpError(400, what + " must be a number");
  double x = v.get<double>();
  if (!std::isfinite(x) || std::fabs(x) > 1e15) throw HttpError(400, what + " must be finite");
  return x;
}

Vec3 vec3(const json& j, const char* key) {
  if (!j.contains(key)) throw HttpError(400, std::string("missing '") + key + "'");
  const json& v = j[key];
  if (!v.is_array() || v.size() != 3) throw HttpError(400, std::string(key) + " must be 3 numbers");
  return {finite(v[0], key), finite(v[1], key), finite(v[2], key)};
}

uint64_t whole(const json& j, const char* key) {
  if (!j.contains(key)) throw HttpError(400, std::string("missing '") + key + "'");
  if (!j[key].is_number_unsigned())
    throw HttpError(400, std::string(key) + " must be an integer >= 0");
  return j[key].get<uint64_t>();
}

// An edge's parent→child map: "to_child" as stored, or "place", where the child
// sits in the parent's frame (its inverse). 12 numbers, row-major 3x4.
Affine edge_map(const json& j) {
  bool to = j.contains("to_child"), place = j.contains("place");
  if (to == place)
    throw HttpError(400, "give exactly one of 'to_child' and 'place' (12 numbers each)");
  const json& v = j[to ? "to_child" : "place"];
  if (!v.is_array() || v.size() != 12) throw HttpError(400, "a map is 12 numbers (3x4, row-major)");
  Affine a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      a.m[r][c] = finite(v[static_cast<size_t>(r * 4 + c)], "a map's entry");
  if (to) return a;
  std::optional<Affine> inv = a.inverse();
  if (!inv) throw HttpError(400, "the map is singular");
  return *inv;
}

// Editing ------------------------------------------------------------------

// Before anything else of a mutating request is looked at.
void require_token(const ServiceState& st, const httplib::Request& req) {
  if (st.options.token.empty())
    throw HttpError(403, "the editor is off: start `boxwood serve` with --token-file");
  if (!bearer_matches(req, st.options.token))
    throw HttpError(401, req.has_header("Authorization") ? "wrong token"
                                                         : "missing Authorization: Bearer <token>");
}

// One edit: the token checked, the store's copy changed in one transaction
// and put in its place, the scene opened again. Returns the generation.
template <class Fn>
uint64_t edit(ServiceState& st, const httplib::Request& req, Fn&& fn) {
  require_token(st, req);
  std::string name = req.matches[1];
  auto served = st.scenes.find(name);
  if (!served) throw HttpError(404, "no scene '" + name + "'");
  if (!served->is_store)
    throw HttpError(409,
                    "scene '" + name + "' is not a store: `boxwood build` it and serve the .db");
  std::lock_guard lock(st.edit_mutex);
  try {
    edit_store_copy(served->source, fn);
  } catch (const EditError& e) {
    int status = e.kind == EditError::Kind::NotFound   ? 404
                 : e.kind == EditError::Kind::Conflict ? 409
                                                       : 400;
    throw HttpError(status, e.what());
  }
  return st.scenes.reopen(name)->scene->generation;
}

NodeId path_id(const httplib::Request& req) {
  std::string text = req.matches[2];
  return static_cast<NodeId>(parse_index(text, "node id"));
}

void create_node(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  json j = parse_body(req);
  Node n;
  std::string kind =
      j.contains("kind") && j["kind"].is_string() ? j["kind"].get<std::string>() : "";
  if (kind == "terminal") {
    only_keys(j, {"kind", "half", "normal", "material"});
    n.kind = NodeKind::Terminal;
    n.half = vec3(j, "half");
    n.normal = vec3(j, "normal");
    n.material = static_cast<uint32_t>(std::min<uint64_t>(whole(j, "material"), ~uint32_t{0}));
  } else if (kind == "interior") {
    only_keys(j, {"kind", "edges"});
    if (!j.contains("edges") || !j["edges"].is_array() || j["edges"].empty() ||
        j["edges"].size() > 4096)
      throw HttpError(400,
                      "an interior node needs 'edges': 1 to 4096 of {child, to_child | place}");
    for (const json& e : j["edges"]) {
      if (!e.is_object()) throw HttpError(400, "each edge is an object");
      only_keys(e, {"child", "to_child", "place"});
      Edge edge;
      edge.child = whole(e, "child");
      edge.to_child = edge_map(e);
      n.children.push_back(edge);
    }
  } else {
    throw HttpError(400, "'kind' must be \"terminal\" or \"interior\"");
  }
  NodeId id = 0;
  uint64_t g = edit(st, req, [&](StoreEditor& e) { id = e.create_node(n); });
  send_json(res, 201, {{"id", id}, {"generation", g}});
}

void patch_node(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  json j = parse_body(req);
  only_keys(j, {"place", "material"});
  NodeId id = path_id(req);
  if (j.contains("material") == j.contains("place"))
    throw HttpError(400, "give exactly one of 'place' (12 numbers) and 'material'");
  uint64_t g;
  if (j.contains("material")) {
    auto m = static_cast<uint32_t>(std::min<uint64_t>(whole(j, "material"), ~uint32_t{0}));
    g = edit(st, req, [&](StoreEditor& e) { e.set_material(id, m); });
  } else {
    const json& v = j["place"];
    json wrapped = {{"to_child", v}};  // `place` moves the node in its own frame
    Affine place = edge_map(wrapped);
    g = edit(st, req, [&](StoreEditor& e) { e.transform_node(id, place); });
  }
  send_json(res, 200, {{"id", id}, {"generation", g}});
}

void delete_node(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  NodeId id = path_id(req);
  uint64_t g = edit(st, req, [&](StoreEditor& e) { e.delete_node(id); });
  send_json(res, 200, {{"id", id}, {"generation", g}});
}

void add_edge(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  json j = parse_body(req);
  only_keys(j, {"child", "to_child", "place"});
  NodeId parent = path_id(req), child = whole(j, "child");
  Affine map = edge_map(j);
  size_t index = 0;
  uint64_t g = edit(st, req, [&](StoreEditor& e) { index = e.add_edge(parent, child, map); });
  send_json(res, 201, {{"id", parent}, {"index", index}, {"generation", g}});
}

size_t edge_index(const httplib::Request& req) {
  return static_cast<size_t>(parse_index(req.matches[3], "edge index"));
}

void patch_edge(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  json j = parse_body(req);
  only_keys(j, {"to_child", "place"});
  NodeId parent = path_id(req);
  size_t index = edge_index(req);
  Affine map = edge_map(j);
  uint64_t g = edit(st, req, [&](StoreEditor& e) { e.set_edge(parent, index, map); });
  send_json(res, 200, {{"id", parent}, {"index", index}, {"generation", g}});
}

void delete_edge(ServiceState& st, const httplib::Request& req, httplib::Response& res) {
  NodeId parent = path_id(req);
  size_t index = edge_index(req);
  uint64_t g = edit(st, req, [&](StoreEditor& e) { e.remove_edge(parent, index); });
  send_json(res, 200, {{"id", parent}, {"index", index}, {"generation", g}});
}

}  // namespace

void install_editor_routes(httplib::Server& server, ServiceState& st) {
  const std::string nodes = R"(/api/scenes/([^/]+)/nodes)";
  const std::string node = nodes + R"(/([^/]+))";
  const std::string edge = node + R"(/edges/([^/]+))";
  auto bind = [&st](void (*fn)(ServiceState&, const httplib::Request&, httplib::Response&)) {
    return [&st, fn](const httplib::Request& req, httplib::Response& res) { fn(st, req, res); };
  };
  // Mutations check the token before they read the body.
  auto mutate = [&st](void (*fn)(ServiceState&, const httplib::Request&, httplib::Response&)) {
    return [&st, fn](const httplib::Request& req, httplib::Response& res) {
      require_token(st, req);
      fn(st, req, res);
    };
  };
  server.Get(nodes, route("nodes", bind(get_root)));
  server.Get(node, route("nodes", bind(get_node)));
  server.Post(nodes, route("edit", mutate(create_node)));
  server.Patch(node, route("edit", mutate(patch_node)));
  server.Delete(node, route("edit", mutate(delete_node)));
  server.Post(node + "/edges", route("edit", mutate(add_edge)));
  server.Patch(edge, route("edit", mutate(patch_edge)));
  server.Delete(edge, route("edit", mutate(delete_edge)));
}

}  // namespace boxwood

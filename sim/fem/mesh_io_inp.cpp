// Abaqus / CalculiX .inp reader and writer (the subset that describes a tetrahedral mesh).
#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_map>

#include "sim/fem/mesh_io.hpp"

namespace pdrig::sim::fem {

namespace {

struct Line {
  std::string text;
  std::string where;  // "file:line"
};

std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

void read_lines(const std::filesystem::path& path, std::vector<Line>& out, int depth) {
  if (depth > 10) throw MeshError(path.string() + ": *INCLUDE nested more than 10 deep");
  std::ifstream in(path);
  if (!in) throw MeshError(path.string() + ": cannot open mesh file");
  std::string s;
  int n = 0;
  while (std::getline(in, s)) {
    ++n;
    s = trim(s);
    if (s.empty() || s.rfind("**", 0) == 0) continue;
    const std::string where = path.string() + ":" + std::to_string(n);
    if (s[0] == '*' && upper(s).rfind("*INCLUDE", 0) == 0) {
      const auto pos = upper(s).find("INPUT=");
      if (pos == std::string::npos) throw MeshError(where + ": *INCLUDE without INPUT=");
      std::string file = trim(s.substr(pos + 6));
      if (auto c = file.find(','); c != std::string::npos) file = trim(file.substr(0, c));
      if (file.size() >= 2 && file.front() == '"') file = file.substr(1, file.size() - 2);
      std::filesystem::path p(file);
      if (p.is_relative()) p = path.parent_path() / p;
      read_lines(p, out, depth + 1);
      continue;
    }
    out.push_back({s, where});
  }
}

// "*ELEMENT, TYPE=C3D10, ELSET=Volume1" -> keyword "*ELEMENT", params {TYPE: C3D10, ELSET: Volume1}
struct Keyword {
  std::string name;
  std::map<std::string, std::string> params;  // keys upper case, values as written
};

Keyword parse_keyword(const std::string& s) {
  Keyword k;
  std::stringstream ss(s);
  std::string item;
  bool first = true;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    if (first) {
      k.name = upper(item);
      first = false;
      continue;
    }
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      k.params[upper(item)] = "";
    else
      k.params[upper(trim(item.substr(0, eq)))] = trim(item.substr(eq + 1));
  }
  return k;
}

std::vector<std::string> fields(const std::string& s) {
  std::vector<std::string> f;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    if (!item.empty()) f.push_back(item);
  }
  return f;
}

long to_long(const std::string& s, const std::string& where) {
  try {
    std::size_t used = 0;
    const long v = std::stol(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw MeshError(where + ": '" + s + "' is not an integer label");
}

double to_double(const std::string& s, const std::string& where) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw MeshError(where + ": '" + s + "' is not a number");
}

bool is_skipped_type(const std::string& t) {
  // Surface, membrane, shell, beam, truss and spring elements: not part of the solid body.
  for (const char* p : {"CPS", "CPE", "CAX", "S3", "S4", "S6", "S8", "M3D", "T3D", "T2D", "B3", "B2", "SPRING", "DASHPOT", "MASS"})
    if (t.rfind(p, 0) == 0) return true;
  return false;
}

}  // namespace

Mesh read_inp(const std::filesystem::path& path) {
  std::vector<Line> lines;
  read_lines(path, lines, 0);
  Mesh mesh;
  mesh.source = path.string();
  bool have_type = false;
  std::unordered_map<long, int> node_index, element_index;
  std::set<long> skipped_elements;
  // Sets are resolved after all nodes and elements are read (sets may come first).
  struct PendingSet {
    std::string name, where;
    bool generate;
    std::vector<std::string> items;
    std::vector<std::string> wheres;
  };
  std::vector<PendingSet> nsets, elsets;

  enum class Block { none, node, element, skip_element, nset, elset } block = Block::none;
  int npe = 0;
  std::string element_set_name;
  std::vector<long> pending;  // an element's numbers across continuation lines
  std::string pending_where;
  int node_nset = -1;  // *NODE, NSET=name: index into nsets
  for (const auto& ln : lines) {
    if (ln.text[0] == '*') {
      if (!pending.empty()) throw MeshError(pending_where + ": element has too few nodes");
      const Keyword kw = parse_keyword(ln.text);
      block = Block::none;
      if (kw.name == "*NODE") {
        block = Block::node;
        node_nset = -1;
        if (auto it = kw.params.find("NSET"); it != kw.params.end()) {
          nsets.push_back({it->second, ln.where, false, {}, {}});
          node_nset = static_cast<int>(nsets.size()) - 1;
        }
      } else if (kw.name == "*ELEMENT") {
        auto it = kw.params.find("TYPE");
        if (it == kw.params.end()) throw MeshError(ln.where + ": *ELEMENT without TYPE=");
        const std::string t = upper(it->second);
        if (t == "C3D4" || t == "C3D10") {
          const ElementType et = t == "C3D4" ? ElementType::tet4 : ElementType::tet10;
          if (have_type && et != mesh.type)
            throw MeshError(ln.where + ": mixed C3D4 and C3D10 elements are not supported");
          mesh.type = et;
          have_type = true;
          npe = nodes_per_element(et);
          block = Block::element;
          element_set_name.clear();
          if (auto es = kw.params.find("ELSET"); es != kw.params.end()) element_set_name = es->second;
        } else if (is_skipped_type(t)) {
          block = Block::skip_element;
        } else {
          throw MeshError(ln.where + ": element type " + it->second +
                          " is not supported (volume elements must be C3D4 or C3D10 tetrahedra)");
        }
      } else if (kw.name == "*NSET" || kw.name == "*ELSET") {
        const std::string key = kw.name == "*NSET" ? "NSET" : "ELSET";
        auto it = kw.params.find(key);
        if (it == kw.params.end() || it->second.empty()) throw MeshError(ln.where + ": " + kw.name + " without " + key + "=");
        PendingSet ps{it->second, ln.where, kw.params.count("GENERATE") > 0, {}, {}};
        (kw.name == "*NSET" ? nsets : elsets).push_back(ps);
        block = kw.name == "*NSET" ? Block::nset : Block::elset;
      }
      continue;
    }
    switch (block) {
      case Block::none:
        break;
      case Block::node: {
        const auto f = fields(ln.text);
        if (f.size() < 3 || f.size() > 4) throw MeshError(ln.where + ": node line needs label, x, y[, z]");
        const long label = to_long(f[0], ln.where);
        if (!node_index.emplace(label, static_cast<int>(mesh.nodes_m.size())).second)
          throw MeshError(ln.where + ": node " + f[0] + " defined twice");
        mesh.nodes_m.emplace_back(to_double(f[1], ln.where), to_double(f[2], ln.where),
                                  f.size() == 4 ? to_double(f[3], ln.where) : 0.0);
        mesh.node_labels.push_back(label);
        if (node_nset >= 0) {
          nsets[node_nset].items.push_back(f[0]);
          nsets[node_nset].wheres.push_back(ln.where);
        }
        break;
      }
      case Block::skip_element: {
        const auto f = fields(ln.text);
        if (!f.empty()) skipped_elements.insert(to_long(f[0], ln.where));
        break;
      }
      case Block::element: {
        if (pending.empty()) pending_where = ln.where;
        for (const auto& s : fields(ln.text)) pending.push_back(to_long(s, ln.where));
        if (static_cast<int>(pending.size()) > npe + 1)
          throw MeshError(pending_where + ": element has " + std::to_string(pending.size() - 1) + " nodes, expected " +
                          std::to_string(npe));
        if (static_cast<int>(pending.size()) == npe + 1) {
          const long label = pending[0];
          const int e = static_cast<int>(mesh.element_labels.size());
          if (!element_index.emplace(label, e).second)
            throw MeshError(pending_where + ": element " + std::to_string(label) + " defined twice");
          mesh.element_labels.push_back(label);
          mesh.connectivity.resize(mesh.connectivity.size() + npe);
          for (int a = 1; a <= npe; ++a) {
            auto it = node_index.find(pending[a]);
            if (it == node_index.end())
              throw MeshError(pending_where + ": element " + std::to_string(label) + " refers to node " +
                              std::to_string(pending[a]) + ", which is not defined (before it)");
            mesh.connectivity[static_cast<std::size_t>(e) * npe + a - 1] = it->second;
          }
          if (!element_set_name.empty()) mesh.element_sets[element_set_name].push_back(e);
          pending.clear();
        }
        break;
      }
      case Block::nset:
      case Block::elset: {
        auto& ps = (block == Block::nset ? nsets : elsets).back();
        for (const auto& s : fields(ln.text)) {
          ps.items.push_back(s);
          ps.wheres.push_back(ln.where);
        }
        break;
      }
    }
  }
  if (!pending.empty()) throw MeshError(pending_where + ": element has too few nodes");
  if (mesh.element_labels.empty())
    throw MeshError(mesh.source + ": no C3D4 or C3D10 elements found");

  // Resolve sets. Items are labels or names of earlier sets of the same kind.
  auto resolve = [&](std::vector<PendingSet>& sets, std::map<std::string, std::vector<int>>& target,
                     const std::unordered_map<long, int>& index, const char* what, bool elements) {
    for (auto& ps : sets) {
      auto& out = target[ps.name];
      if (ps.generate) {
        if (ps.items.size() % 3 != 0) throw MeshError(ps.where + ": GENERATE needs start, end, step");
        std::vector<std::string> items, wheres;
        for (std::size_t i = 0; i < ps.items.size(); i += 3) {
          const long a = to_long(ps.items[i], ps.wheres[i]), b = to_long(ps.items[i + 1], ps.wheres[i]),
                     st = to_long(ps.items[i + 2], ps.wheres[i]);
          if (st <= 0 || b < a) throw MeshError(ps.wheres[i] + ": GENERATE range must have start <= end and step > 0");
          for (long l = a; l <= b; l += st) {
            items.push_back(std::to_string(l));
            wheres.push_back(ps.wheres[i]);
          }
        }
        ps.items = std::move(items);
        ps.wheres = std::move(wheres);
      }
      for (std::size_t i = 0; i < ps.items.size(); ++i) {
        const std::string& s = ps.items[i];
        const std::string& where = ps.wheres[i];
        if (!s.empty() && (std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == '-')) {
          const long label = to_long(s, where);
          auto it = index.find(label);
          if (it != index.end()) {
            out.push_back(it->second);
          } else if (!(elements && skipped_elements.count(label))) {
            throw MeshError(where + ": set " + ps.name + " refers to " + what + " " + s + ", which is not defined");
          }
        } else {
          auto it = target.find(s);
          if (it == target.end() || it->first == ps.name)
            throw MeshError(where + ": set " + ps.name + " refers to set " + s + ", which is not defined");
          out.insert(out.end(), it->second.begin(), it->second.end());
        }
      }
    }
    for (auto it = target.begin(); it != target.end();) {
      std::sort(it->second.begin(), it->second.end());
      it->second.erase(std::unique(it->second.begin(), it->second.end()), it->second.end());
      // An element set made only of skipped (surface) elements is dropped.
      if (elements && it->second.empty())
        it = target.erase(it);
      else
        ++it;
    }
  };
  resolve(nsets, mesh.node_sets, node_index, "node", false);
  resolve(elsets, mesh.element_sets, element_index, "element", true);
  validate(mesh);
  return mesh;
}

void write_inp(const Mesh& mesh, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw MeshError(path.string() + ": cannot write");
  out.precision(17);
  out << "** written by pdrig (sim/fem)\n*NODE\n";
  auto nlabel = [&](int i) { return mesh.node_labels.empty() ? long(i + 1) : mesh.node_labels[i]; };
  for (std::size_t i = 0; i < mesh.node_count(); ++i) {
    const auto& p = mesh.nodes_m[i];
    out << nlabel(static_cast<int>(i)) << ", " << p.x() << ", " << p.y() << ", " << p.z() << "\n";
  }
  const int npe = nodes_per_element(mesh.type);
  out << "*ELEMENT, TYPE=" << (mesh.type == ElementType::tet4 ? "C3D4" : "C3D10") << ", ELSET=body\n";
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    out << (mesh.element_labels.empty() ? long(e + 1) : mesh.element_labels[e]);
    for (int a = 0; a < npe; ++a) out << ", " << nlabel(mesh.element(e)[a]);
    out << "\n";
  }
  for (const auto& [name, set] : mesh.node_sets) {
    out << "*NSET, NSET=" << name << "\n";
    for (std::size_t i = 0; i < set.size(); ++i) out << nlabel(set[i]) << ((i % 8 == 7 || i + 1 == set.size()) ? "\n" : ", ");
  }
  if (!out) throw MeshError(path.string() + ": write failed");
}

}  // namespace pdrig::sim::fem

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

/// A *NSET or *ELSET as read: items are labels or names of earlier sets of the same
/// kind; resolved once every node and element is known (sets may come first).
struct PendingSet {
  std::string name, where;
  bool generate;
  std::vector<std::string> items;
  std::vector<std::string> wheres;
};

/// GENERATE sets: "start, end, step" triples become the labels they stand for.
void expand_generate(PendingSet& ps) {
  if (ps.items.size() % 3 != 0) throw MeshError(ps.where + ": GENERATE needs start, end, step");
  std::vector<std::string> items, wheres;
  for (std::size_t i = 0; i < ps.items.size(); i += 3) {
    const long a = to_long(ps.items[i], ps.wheres[i]), b = to_long(ps.items[i + 1], ps.wheres[i]),
               st = to_long(ps.items[i + 2], ps.wheres[i]);
    if (st <= 0 || b < a)
      throw MeshError(ps.wheres[i] + ": GENERATE " + ps.items[i] + ", " + ps.items[i + 1] + ", " + ps.items[i + 2] +
                      ": range must have start <= end and step > 0");
    for (long l = a; l <= b; l += st) {
      items.push_back(std::to_string(l));
      wheres.push_back(ps.wheres[i]);
    }
  }
  ps.items = std::move(items);
  ps.wheres = std::move(wheres);
}

/// The line-by-line state of one .inp file: which keyword block a data line belongs
/// to, and the mesh, label indexes and sets built so far.
class InpParser {
 public:
  explicit InpParser(const std::filesystem::path& path) { mesh_.source = path.string(); }

  void line(const Line& ln) {
    if (ln.text[0] == '*')
      keyword(ln);
    else
      data(ln);
  }

  /// After the last line: checks, resolves the sets, validates.
  Mesh finish() {
    if (!pending_.empty()) throw MeshError(pending_where_ + ": element has too few nodes");
    if (mesh_.element_labels.empty()) throw MeshError(mesh_.source + ": no C3D4 or C3D10 elements found");
    resolve(nsets_, mesh_.node_sets, node_index_, "node", false);
    resolve(elsets_, mesh_.element_sets, element_index_, "element", true);
    validate(mesh_);
    return std::move(mesh_);
  }

 private:
  enum class Block { none, node, element, skip_element, nset, elset };

  void keyword(const Line& ln) {
    if (!pending_.empty()) throw MeshError(pending_where_ + ": element has too few nodes");
    const Keyword kw = parse_keyword(ln.text);
    block_ = Block::none;
    if (kw.name == "*NODE")
      start_nodes(kw, ln);
    else if (kw.name == "*ELEMENT")
      start_elements(kw, ln);
    else if (kw.name == "*NSET" || kw.name == "*ELSET")
      start_set(kw, ln);
  }

  void start_nodes(const Keyword& kw, const Line& ln) {
    block_ = Block::node;
    node_nset_ = -1;
    if (auto it = kw.params.find("NSET"); it != kw.params.end()) {
      nsets_.push_back({it->second, ln.where, false, {}, {}});
      node_nset_ = static_cast<int>(nsets_.size()) - 1;
    }
  }

  void start_elements(const Keyword& kw, const Line& ln) {
    auto it = kw.params.find("TYPE");
    if (it == kw.params.end()) throw MeshError(ln.where + ": *ELEMENT without TYPE=");
    const std::string t = upper(it->second);
    if (t == "C3D4" || t == "C3D10") {
      const ElementType et = t == "C3D4" ? ElementType::tet4 : ElementType::tet10;
      if (have_type_ && et != mesh_.type)
        throw MeshError(ln.where + ": mixed C3D4 and C3D10 elements are not supported");
      mesh_.type = et;
      have_type_ = true;
      npe_ = nodes_per_element(et);
      block_ = Block::element;
      element_set_name_.clear();
      if (auto es = kw.params.find("ELSET"); es != kw.params.end()) element_set_name_ = es->second;
    } else if (is_skipped_type(t)) {
      block_ = Block::skip_element;
    } else {
      throw MeshError(ln.where + ": element type " + it->second +
                      " is not supported (volume elements must be C3D4 or C3D10 tetrahedra)");
    }
  }

  void start_set(const Keyword& kw, const Line& ln) {
    const bool nodes = kw.name == "*NSET";
    const std::string key = nodes ? "NSET" : "ELSET";
    auto it = kw.params.find(key);
    if (it == kw.params.end() || it->second.empty())
      throw MeshError(ln.where + ": " + kw.name + " without " + key + "=");
    PendingSet ps{it->second, ln.where, kw.params.count("GENERATE") > 0, {}, {}};
    (nodes ? nsets_ : elsets_).push_back(ps);
    block_ = nodes ? Block::nset : Block::elset;
  }

  void data(const Line& ln) {
    switch (block_) {
      case Block::none: break;
      case Block::node: node_line(ln); break;
      case Block::skip_element: {
        const auto f = fields(ln.text);
        if (!f.empty()) skipped_elements_.insert(to_long(f[0], ln.where));
        break;
      }
      case Block::element: element_line(ln); break;
      case Block::nset:
      case Block::elset: {
        auto& ps = (block_ == Block::nset ? nsets_ : elsets_).back();
        for (const auto& s : fields(ln.text)) {
          ps.items.push_back(s);
          ps.wheres.push_back(ln.where);
        }
        break;
      }
    }
  }

  void node_line(const Line& ln) {
    const auto f = fields(ln.text);
    if (f.size() < 3 || f.size() > 4)
      throw MeshError(ln.where + ": node line needs label, x, y[, z] (got " + std::to_string(f.size()) + " fields)");
    const long label = to_long(f[0], ln.where);
    if (!node_index_.emplace(label, static_cast<int>(mesh_.nodes_m.size())).second)
      throw MeshError(ln.where + ": node " + f[0] + " defined twice");
    mesh_.nodes_m.emplace_back(to_double(f[1], ln.where), to_double(f[2], ln.where),
                               f.size() == 4 ? to_double(f[3], ln.where) : 0.0);
    mesh_.node_labels.push_back(label);
    if (node_nset_ >= 0) {
      nsets_[node_nset_].items.push_back(f[0]);
      nsets_[node_nset_].wheres.push_back(ln.where);
    }
  }

  /// An element's label and nodes, possibly over continuation lines.
  void element_line(const Line& ln) {
    if (pending_.empty()) pending_where_ = ln.where;
    for (const auto& s : fields(ln.text)) pending_.push_back(to_long(s, ln.where));
    if (static_cast<int>(pending_.size()) > npe_ + 1)
      throw MeshError(pending_where_ + ": element has " + std::to_string(pending_.size() - 1) + " nodes, expected " +
                      std::to_string(npe_));
    if (static_cast<int>(pending_.size()) == npe_ + 1) add_element();
  }

  void add_element() {
    const long label = pending_[0];
    const int e = static_cast<int>(mesh_.element_labels.size());
    if (!element_index_.emplace(label, e).second)
      throw MeshError(pending_where_ + ": element " + std::to_string(label) + " defined twice");
    mesh_.element_labels.push_back(label);
    mesh_.connectivity.resize(mesh_.connectivity.size() + npe_);
    for (int a = 1; a <= npe_; ++a) {
      auto it = node_index_.find(pending_[a]);
      if (it == node_index_.end())
        throw MeshError(pending_where_ + ": element " + std::to_string(label) + " refers to node " +
                        std::to_string(pending_[a]) + ", which is not defined (before it)");
      mesh_.connectivity[static_cast<std::size_t>(e) * npe_ + a - 1] = it->second;
    }
    if (!element_set_name_.empty()) mesh_.element_sets[element_set_name_].push_back(e);
    pending_.clear();
  }

  /// Sets become sorted, duplicate-free index lists; an element set made only of
  /// skipped (surface) elements is dropped.
  void resolve(std::vector<PendingSet>& sets, std::map<std::string, std::vector<int>>& target,
               const std::unordered_map<long, int>& index, const char* what, bool elements) const {
    for (auto& ps : sets) {
      auto& out = target[ps.name];
      if (ps.generate) expand_generate(ps);
      for (std::size_t i = 0; i < ps.items.size(); ++i) resolve_item(ps, i, target, index, what, elements, out);
    }
    for (auto it = target.begin(); it != target.end();) {
      std::sort(it->second.begin(), it->second.end());
      it->second.erase(std::unique(it->second.begin(), it->second.end()), it->second.end());
      if (elements && it->second.empty())
        it = target.erase(it);
      else
        ++it;
    }
  }

  /// Item i of a set: a label (skipped elements are left out), or an earlier set's name.
  void resolve_item(const PendingSet& ps, std::size_t i, const std::map<std::string, std::vector<int>>& target,
                    const std::unordered_map<long, int>& index, const char* what, bool elements,
                    std::vector<int>& out) const {
    const std::string& s = ps.items[i];
    const std::string& where = ps.wheres[i];
    if (!s.empty() && (std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == '-')) {
      const long label = to_long(s, where);
      auto it = index.find(label);
      if (it != index.end()) {
        out.push_back(it->second);
      } else if (!(elements && skipped_elements_.count(label))) {
        throw MeshError(where + ": set " + ps.name + " refers to " + what + " " + s + ", which is not defined");
      }
    } else {
      auto it = target.find(s);
      if (it == target.end() || it->first == ps.name)
        throw MeshError(where + ": set " + ps.name + " refers to set " + s + ", which is not defined");
      out.insert(out.end(), it->second.begin(), it->second.end());
    }
  }

  Mesh mesh_;
  bool have_type_ = false;
  std::unordered_map<long, int> node_index_, element_index_;
  std::set<long> skipped_elements_;
  std::vector<PendingSet> nsets_, elsets_;
  Block block_ = Block::none;
  int npe_ = 0;                    // nodes per element of the current *ELEMENT block
  std::string element_set_name_;   // its ELSET=, if any
  std::vector<long> pending_;      // an element's numbers across continuation lines
  std::string pending_where_;
  int node_nset_ = -1;             // *NODE, NSET=name: index into nsets_
};

}  // namespace

Mesh read_inp(const std::filesystem::path& path) {
  std::vector<Line> lines;
  read_lines(path, lines, 0);
  InpParser parser(path);
  for (const auto& ln : lines) parser.line(ln);
  return parser.finish();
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

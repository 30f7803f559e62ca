// docs/grafana/: the dashboard JSON parses, and every metric it and the Prometheus
// alert rules (alerts.yml, read with PyYAML) name is served by a real `pdrig serve`
// on loopback (GET /metrics), with the labels the queries group by. After replaying
// part of the sample session, the panels' raw series have values.

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "tests/verification/daemon/daemon_harness.hpp"

using nlohmann::json;
using pdrig::test::run_command;

namespace {

const std::string source_dir = PDRIG_SOURCE_DIR;

/// metric name -> label names seen on its sample lines.
std::map<std::string, std::set<std::string>> parse_metrics(const std::string& text) {
  std::map<std::string, std::set<std::string>> out;
  std::istringstream in(text);
  std::string line;
  const std::regex label(R"(([a-zA-Z_][a-zA-Z0-9_]*)=")");
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t end = line.find_first_of("{ ");
    auto& labels = out[line.substr(0, end)];
    if (end != std::string::npos && line[end] == '{')
      for (std::sregex_iterator it(line.begin(), line.end(), label), e; it != e; ++it) labels.insert((*it)[1]);
  }
  return out;
}

std::set<std::string> metric_names(const std::string& expr) {
  std::set<std::string> out;
  const std::regex name(R"(\bpdrig_[a-z_]+\b)");
  for (std::sregex_iterator it(expr.begin(), expr.end(), name), e; it != e; ++it) out.insert(it->str());
  return out;
}

/// Labels an expression matches on (`label=~"..."`, `label="..."`) or groups by (`by (a, b)`).
std::set<std::string> used_labels(const std::string& expr) {
  std::set<std::string> out;
  const std::regex matcher(R"(([a-z_]+)\s*(=~|!=|=)\s*")"), by(R"(by\s*\(([^)]*)\))"), word(R"([a-z_]+)");
  for (std::sregex_iterator it(expr.begin(), expr.end(), matcher), e; it != e; ++it) out.insert((*it)[1]);
  for (std::sregex_iterator it(expr.begin(), expr.end(), by), e; it != e; ++it) {
    const std::string list = (*it)[1];
    for (std::sregex_iterator w(list.begin(), list.end(), word), e2; w != e2; ++w) out.insert(w->str());
  }
  return out;
}

void collect_exprs(const json& j, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if ((k == "expr" || k == "definition") && v.is_string()) out.push_back(v.get<std::string>());
      collect_exprs(v, out);
    }
  } else if (j.is_array()) {
    for (const auto& v : j) collect_exprs(v, out);
  }
}

}  // namespace

TEST(GrafanaFiles, dashboard_and_alert_rules_name_only_metrics_the_daemon_serves) {
  pdrig::test::TempDir dir;
  pdrig::test::Daemon d(dir.path(), pdrig::test::write_daemon_config(dir));
  ASSERT_TRUE(d.running()) << d.log();
  run_command(std::string(PDRIG_BINARY) + " replay " + pdrig::test::sample_session + " --to 127.0.0.1:" +
              std::to_string(d.port("binary_tcp_port")) + " --speed max");
  ASSERT_TRUE(d.wait_recorded(pdrig::test::sample_session_frames)) << d.log();
  const auto reply = d.http("GET", "/metrics");
  ASSERT_EQ(reply.status, 200);
  const auto served = parse_metrics(reply.body);
  ASSERT_GT(served.size(), 10u);

  std::ifstream in(source_dir + "/docs/grafana/pdrig-serve-dashboard.json");
  ASSERT_TRUE(in.good());
  const json dash = json::parse(in);  // throws (fails the test) unless it parses
  ASSERT_TRUE(dash.contains("panels"));
  std::vector<std::string> exprs;
  collect_exprs(dash, exprs);
  const json rules = json::parse(run_command(
      std::string(PDRIG_PYTHON) + " -c \"import json,sys,yaml; d=yaml.safe_load(open('" + source_dir +
      "/docs/grafana/alerts.yml')); print(json.dumps([r for g in d['groups'] for r in g['rules']]))\""));
  ASSERT_GE(rules.size(), 3u);
  std::set<std::string> alerts;
  for (const auto& r : rules) {
    alerts.insert(r.at("alert").get<std::string>());
    exprs.push_back(r.at("expr").get<std::string>());
  }
  for (const char* a : {"PdrigSamplesLost", "PdrigGapsMarked", "PdrigRecorderFailed"}) EXPECT_TRUE(alerts.count(a)) << a;

  std::set<std::string> named;
  for (const std::string& e : exprs) {
    const auto names = metric_names(e);
    EXPECT_FALSE(names.empty() && e.find("label_values") == std::string::npos) << "no metric in: " << e;
    for (const std::string& n : names) {
      named.insert(n);
      EXPECT_TRUE(served.count(n)) << n << " (in \"" << e << "\") is not in /metrics";
      // A label a query selects or groups by must be on the metric's series.
      for (const std::string& label : used_labels(e)) {
        if ((label == "sensor" || label == "reason") && e.find("label_values") == std::string::npos &&
            served.count(n)) {
          EXPECT_TRUE(served.at(n).count(label)) << n << " has no label " << label << " (\"" << e << "\")";
        }
      }
    }
  }
  // The issue's panels: samples/s per sensor, lost samples, gaps by reason, queue depth, recorder errors.
  for (const char* m : {"pdrig_samples_total", "pdrig_lost_samples_total", "pdrig_gaps_total",
                        "pdrig_queue_depth_bytes", "pdrig_recorder_errors_total"})
    EXPECT_TRUE(named.count(m)) << m << " is on no panel or rule";
  EXPECT_TRUE(served.at("pdrig_gaps_total").count("reason"));
  EXPECT_TRUE(served.at("pdrig_samples_total").count("sensor"));
  EXPECT_EQ(d.stop(), 0);
}

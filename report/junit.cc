#include "report/junit.h"

#include <cmath>
#include <map>
#include <sstream>

#include "core/yaml_fields.h"
#include "report/html.h"

namespace monofrontier::report {
namespace {

// XML text and attribute values: the HTML escapes (also XML's), and
// control characters, which XML 1.0 does not allow, as blanks.
std::string Escape(const std::string& s) {
  std::string clean = s;
  for (char& c : clean) {
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') c = ' ';
  }
  return HtmlEscape(clean);
}

struct Case {
  std::string name;
  std::vector<std::string> failures, errors;
};

bool Same(double a, double b) { return std::abs(a - b) <= 1e-6; }

}  // namespace

std::string JunitXml(const scoring::Results& results,
                     const std::vector<scoring::BoundCheck>& checks) {
  const std::string suite = results.suite.empty() ? "monofrontier" : results.suite;
  std::ostringstream body;
  int tests = 0, failures = 0, errors = 0;
  for (const scoring::ResultsMethod& method : results.methods) {
    if (method.mode == "smoothing") continue;
    std::vector<Case> cases;
    bool pooled_checked = false;
    for (const scoring::BoundCheck& c : checks) pooled_checked |= c.method == method.name && c.pooled;
    if (pooled_checked) cases.push_back({"pooled", {}, {}});
    for (const scoring::ResultsCell& cell : method.cells) {
      Case k;
      k.name = cell.frontier_type + " " + yaml_fields::FormatNumber(cell.angle_deg) + "° " +
               yaml_fields::FormatNumber(cell.distance_m) + " m";
      // The runs of this cell the method failed on.
      if (method.failures) {
        for (const scoring::RunFailure& f : *method.failures) {
          for (const scoring::ResultsRun& r : results.runs) {
            if (r.name == f.run && r.frontier_type == cell.frontier_type &&
                Same(r.angle_deg.value_or(0), cell.angle_deg) &&
                Same(r.distance_m.value_or(0), cell.distance_m)) {
              k.errors.push_back(f.run + ": " + f.reason);
            }
          }
        }
      }
      cases.push_back(std::move(k));
    }
    for (const scoring::BoundCheck& c : checks) {
      if (c.method != method.name || c.ok) continue;
      for (Case& k : cases) {
        if (k.name == c.Where()) k.failures.push_back(c.Message());
      }
    }
    int suite_failures = 0, suite_errors = 0;
    for (const Case& k : cases) {
      suite_failures += k.failures.empty() ? 0 : 1;
      suite_errors += k.errors.empty() ? 0 : 1;
    }
    tests += static_cast<int>(cases.size());
    failures += suite_failures;
    errors += suite_errors;
    body << "  <testsuite name=\"" << Escape(method.name) << "\" tests=\"" << cases.size()
         << "\" failures=\"" << suite_failures << "\" errors=\"" << suite_errors
         << "\" skipped=\"0\">\n";
    for (const Case& k : cases) {
      body << "    <testcase name=\"" << Escape(k.name) << "\" classname=\"" << Escape(suite)
           << "." << Escape(method.name) << "\"";
      if (k.failures.empty() && k.errors.empty()) {
        body << "/>\n";
        continue;
      }
      body << ">\n";
      // One element of each kind per test case (what the reporters show);
      // every violation or failed run is listed in its text.
      auto element = [&body](const char* tag, const char* type,
                             const std::vector<std::string>& lines) {
        if (lines.empty()) return;
        std::string text;
        for (const std::string& l : lines) text += l + "\n";
        body << "      <" << tag << " message=\"" << Escape(lines.front())
             << (lines.size() > 1 ? " (and " + std::to_string(lines.size() - 1) + " more)" : "")
             << "\" type=\"" << type << "\">" << Escape(text) << "</" << tag << ">\n";
      };
      element("failure", "bound", k.failures);
      element("error", "run failed", k.errors);
      body << "    </testcase>\n";
    }
    body << "  </testsuite>\n";
  }
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<testsuites name=\"" << Escape(suite) << "\" tests=\"" << tests << "\" failures=\""
      << failures << "\" errors=\"" << errors << "\">\n"
      << body.str() << "</testsuites>\n";
  return xml.str();
}

}  // namespace monofrontier::report

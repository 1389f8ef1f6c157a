#include "report/report.h"

#include <filesystem>

#include "core/files.h"
#include "report/results_file.h"

namespace monofrontier::report {

namespace fs = std::filesystem;

Status ReportOptions::Check() const {
  if (max_runs_with_images < 0) {
    return Error{"ReportOptions.max_runs_with_images: must be >= 0, got " +
                 std::to_string(max_runs_with_images)};
  }
  if (max_image_width_px <= 0) {
    return Error{"ReportOptions.max_image_width_px: must be > 0, got " +
                 std::to_string(max_image_width_px)};
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    return Error{"ReportOptions.jpeg_quality: must be in [1, 100], got " +
                 std::to_string(jpeg_quality)};
  }
  if (!(target_fp_percent >= 0.0)) {
    return Error{"ReportOptions.target_fp_percent: must be >= 0, got " +
                 std::to_string(target_fp_percent)};
  }
  if (!(target_fn_percent >= 0.0)) {
    return Error{"ReportOptions.target_fn_percent: must be >= 0, got " +
                 std::to_string(target_fn_percent)};
  }
  return Status::Ok();
}

Status WriteReports(const std::string& out_dir, const ReportOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  const fs::path out(out_dir);
  const std::string results_path = (out / "results.json").string();
  std::error_code ec;
  if (!fs::exists(results_path, ec)) {
    return Error{results_path + ": no such file (run `monofrontier suite` first)"};
  }
  Result<std::string> text = ReadFile(results_path);
  if (!text.ok()) return text.error();
  Result<nlohmann::json> results = ParseJsonText(*text, results_path);
  if (!results.ok()) return results.error();

  Result<std::string> markdown = RenderTableMarkdown(*results);
  if (!markdown.ok()) return Error{results_path + ": " + markdown.error().message};
  Result<std::string> html = RenderReportHtml(*results, out_dir, options);
  if (!html.ok()) return html.error();

  const std::string md_path = (out / "table.md").string();
  const std::string html_path = (out / "report.html").string();
  MF_RETURN_IF_ERROR(WriteFileAtomic(md_path, *markdown));
  log << "wrote " << md_path << "\n";
  MF_RETURN_IF_ERROR(WriteFileAtomic(html_path, *html));
  log << "wrote " << html_path << " (" << (html->size() + 1023) / 1024 << " KiB)\n";
  return Status::Ok();
}

}  // namespace monofrontier::report

#include "report/report.h"

#include <filesystem>

#include "core/files.h"
#include "report/results_file.h"
#include "scoring/run_score.h"

namespace monofrontier::report {

namespace fs = std::filesystem;

Status ReportOptions::Check() const {
  return OptionCheck("ReportOptions")
      .AtLeast("max_runs_with_images", max_runs_with_images, 0)
      .That(max_image_width_px > 0, "max_image_width_px", "> 0", max_image_width_px)
      .That(jpeg_quality >= 1 && jpeg_quality <= 100, "jpeg_quality", "in [1, 100]", jpeg_quality)
      .Ge("target_fp_percent", target_fp_percent, 0)
      .Ge("target_fn_percent", target_fn_percent, 0);
}

Status WriteReports(const std::string& out_dir, const ReportOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  const fs::path out(out_dir);
  const std::string results_path = (out / "results.json").string();
  std::error_code ec;
  if (!fs::exists(results_path, ec)) {
    return Error{results_path + ": no such file (run `monofrontier suite` first)"};
  }
  MF_ASSIGN_OR_RETURN(nlohmann::json results, scoring::ReadJsonFile(results_path));

  Result<std::string> markdown = RenderTableMarkdown(results);
  if (!markdown.ok()) return Error{results_path + ": " + markdown.error().message};
  MF_ASSIGN_OR_RETURN(std::string html, RenderReportHtml(results, out_dir, options));

  const std::string md_path = (out / "table.md").string();
  const std::string html_path = (out / "report.html").string();
  MF_RETURN_IF_ERROR(WriteFileAtomic(md_path, *markdown));
  log << "wrote " << md_path << "\n";
  MF_RETURN_IF_ERROR(WriteFileAtomic(html_path, html));
  log << "wrote " << html_path << " (" << (html.size() + 1023) / 1024 << " KiB)\n";
  return Status::Ok();
}

}  // namespace monofrontier::report

#include <cstdio>
#include <string>

#include "io/config_io.h"
#include "io/plan_io.h"
#include "io/report_html.h"
#include "io/scans_io.h"
#include "io/verify_html.h"
#include "io/verify_io.h"
#include "solver/report_data.h"
#include "tools/args.h"
#include "tools/commands.h"

namespace lpcal {

void WriteCalibrationReport(const ResultRecord& result, const ScanSet& scans,
                            const ParamVector* truth, const std::string& result_path,
                            const std::string& scans_path, const std::string& html_path,
                            const std::string& ply_path, const std::string& plan_path) {
  const ReportData data = BuildReportData(scans, result.configuration.values,
                                          result.configuration.plate, result.gate_mm);
  const DeviationStats& st = data.stats;
  std::printf(
      "deviations: %zu accepted, %zu beyond the gate; mean %.5f mm, std %.5f mm, skewness %.3f, "
      "kurtosis %.3f\n",
      st.points, st.rejected, st.mean, st.std, st.skewness, st.kurtosis);
  ReportInputs in;
  in.result = &result;
  in.data = &data;
  in.truth = truth;
  in.result_path = result_path;
  in.scans_path = scans_path;
  PlanRecord plan;
  if (!plan_path.empty()) {
    plan = ReadPlanFile(plan_path);
    in.plan = &plan;
    in.plan_path = plan_path;
  }
  if (!html_path.empty()) {
    WriteReportHtml(in, html_path);
    std::printf("wrote the report %s\n", html_path.c_str());
  }
  if (!ply_path.empty()) {
    WriteDeviationPly(data, ply_path);
    std::printf("wrote %zu points coloured by deviation to %s\n", data.points.size(),
                ply_path.c_str());
  }
}

int RunReport(int argc, char** argv) {
  Args args("report",
            "Writes the calibration report: one self-contained HTML file (parameters with\n"
            "their uncertainty, the deviations' histogram with skewness and kurtosis, the\n"
            "deviation map, the cloud from above, convergence, correlations, the GUM budget,\n"
            "identifiability) that opens in any browser without a network; and, with --ply,\n"
            "the cloud in the plate frame coloured by deviation. With --verify (and no --result):\n"
            "the verify page of an lpcal verify file instead.",
            {{"result", "FILE", "calibration result (lpcal-result/1)", ""},
             {"scans", "FILE", "the scans it was calibrated from (lpcal-scans/1)", ""},
             {"out", "FILE", "report (.html)", ""},
             {"ply", "FILE", "also the cloud coloured by deviation (.ply)", ""},
             {"truth", "FILE", "true parameters, shown beside the result (simulations)", ""},
             {"plan", "FILE",
              "the plan the scans followed (lpcal-plan/1): its predicted std beside the "
              "achieved",
              ""},
             {"verify", "FILE", "an lpcal verify decision (lpcal-verify/1): its page", ""}});
  if (!args.Parse(argc, argv)) return 0;
  if (args.Has("verify")) {
    if (args.Has("result") || args.Has("scans") || args.Has("plan") || args.Has("ply")) {
      throw UsageError(
          "--verify renders the verify page alone (no --result, --scans, --plan, "
          "--ply)");
    }
    const std::string verify_path = args.Get("verify");
    const std::string out_path = args.Required("out");
    RefuseOverwrite(out_path, verify_path);
    WriteVerifyHtml(ReadVerifyFile(verify_path), out_path);
    std::printf("wrote the verify page %s\n", out_path.c_str());
    return 0;
  }
  const std::string result_path = args.Required("result");
  const std::string scans_path = args.Required("scans");
  const std::string out_path = args.Required("out");
  const std::string ply_path = args.Has("ply") ? args.Get("ply") : "";
  for (const std::string& out : {out_path, ply_path}) {
    if (out.empty()) continue;
    RefuseOverwrite(out, result_path);
    RefuseOverwrite(out, scans_path);
    if (args.Has("truth")) RefuseOverwrite(out, args.Get("truth"));
    if (args.Has("plan")) RefuseOverwrite(out, args.Get("plan"));
  }
  const ResultRecord result = ReadResultFile(result_path);
  ParamVector truth{};
  if (args.Has("truth")) truth = ReadParameterValues(args.Get("truth"));
  const ScanSet scans = ReadScans(scans_path);
  WriteCalibrationReport(result, scans, args.Has("truth") ? &truth : nullptr, result_path,
                         scans_path, out_path, ply_path, args.Has("plan") ? args.Get("plan") : "");
  return 0;
}

}  // namespace lpcal

// Speed of the certificate: fast evaluator, Ipopt certifier, `ofbverify check` wall time
// including process start, and a 50 x 50 certified region. Prints medians of repeated runs.
// Usage: build/bin/verify-bench [--repeats N]
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "ofbtune/certificate/certificate.h"
#include "ofbtune/certificate/region.h"
#include "ofbtune/ipopt/certifier.h"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Median over `repeats` of the time of one call of f (f is run `inner` times per sample), seconds.
double Time(int repeats, int inner, const std::function<void()>& f) {
  std::vector<double> samples;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    for (int i = 0; i < inner; ++i) f();
    samples.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / inner);
  }
  return Median(samples);
}

int RunProcess(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", 0x1 /*O_WRONLY*/, 0);
  pid_t pid;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) return -1;
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string SelfDir() {
  char buffer[4096];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  std::string path(buffer, n > 0 ? n : 0);
  return path.substr(0, path.rfind('/'));
}

void Report(const char* what, double seconds, double limit_s, const char* unit) {
  const double scale = std::string(unit) == "us" ? 1e6 : 1e3;
  std::printf("  %-52s %10.3f %s   (limit %g %s: %s)\n", what, seconds * scale, unit, limit_s * scale, unit,
              seconds <= limit_s ? "ok" : "OVER");
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 21;
  CLI::App app{"verify-bench: speed of the condition (21) certificate (medians of repeated runs)"};
  app.add_option("--repeats", repeats, "Samples per figure (median reported)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  ofbtune::Gains g;
  g.alpha = 2.0;
  g.k1 = 110.0;
  g.k2 = 38.0;
  g.k3 = 2.0;
  g.omega = 0.1;
  g.psi = 1.0;
  const ofbtune::DelaySet box = ofbtune::DelaySet::Box(0.012, 2e-4);
  const ofbtune::DelaySet curve =
      ofbtune::DelaySet::ProfileCurve(ofbtune::DelayProfile::Sinusoid(0.002, 0.1, 0.010));
  ofbtune::CertificateOptions fixed;
  fixed.omega_fixed = 0.05;
  volatile double sink = 0.0;

  std::printf("verify-bench: medians of %d samples\n", repeats);
  Report("fast evaluator ComputeBestMargin, box", Time(repeats, 20000, [&] {
           sink = sink + ofbtune::ComputeBestMargin(g, box).margin;
         }), 10e-6, "us");
  Report("fast evaluator, box, omega fixed", Time(repeats, 20000, [&] {
           sink = sink + ofbtune::ComputeBestMargin(g, box, fixed).margin;
         }), 10e-6, "us");
  Report("fast evaluator, sinusoid curve (2001+ points)", Time(repeats, 2000, [&] {
           sink = sink + ofbtune::ComputeBestMargin(g, curve).margin;
         }), 10e-6, "us");
  Report("Ipopt certifier Certify, box (in process)", Time(repeats, 1, [&] {
           sink = sink + ofbtune::Certify(g, box).margin;
         }), 50e-3, "ms");
  Report("Ipopt certifier Certify, sinusoid curve (in process)", Time(repeats, 1, [&] {
           sink = sink + ofbtune::Certify(g, curve).margin;
         }), 50e-3, "ms");
  ofbtune::RegionOptions region;
  region.phi1_s = 0.012;
  region.phi2 = 2e-4;
  region.alpha = ofbtune::GridAxis::Parse("0.25:10:50", "--alpha");
  region.k = ofbtune::GridAxis::Parse("10:400:50", "--k");
  Report("ComputeRegion 50 x 50 (in process)", Time(std::max(3, repeats / 3), 1, [&] {
           sink = sink + ofbtune::ComputeRegion(region).best.margin;
         }), 1.0, "ms");

  const std::string bin = SelfDir() + "/ofbverify";
  if (access(bin.c_str(), X_OK) != 0) {
    std::printf("  (%s not built: skipping the process figures)\n", bin.c_str());
    return 0;
  }
  const std::string gains = "/tmp/verify_bench_gains_" + std::to_string(getpid()) + ".json";
  std::ofstream(gains) << R"({"alpha": 2, "k1": 110, "k2": 38, "k3": 2, "omega": 0.1, "psi": 1,
                             "gamma_w": 1e4, "gamma_v1": 1e3, "gamma_v2": 1e3})";
  int status = 0;
  Report("`ofbverify check GAINS --delay-max-ms 12 --delay-rate-max 2e-4`", Time(repeats, 1, [&] {
           status = RunProcess({bin, "check", gains, "--delay-max-ms", "12", "--delay-rate-max", "2e-4"});
         }), 50e-3, "ms");
  if (status != 0) std::printf("    (unexpected exit status %d)\n", status);
  Report("`ofbverify check ... --json`", Time(repeats, 1, [&] {
           status = RunProcess({bin, "check", gains, "--delay-max-ms", "12", "--delay-rate-max", "2e-4", "--json"});
         }), 50e-3, "ms");
  const std::string scenario = "/tmp/verify_bench_scenario_" + std::to_string(getpid()) + ".toml";
  std::ofstream(scenario) << "[scenario]\nname = \"bench\"\nduration_s = 20.0\n[delay.controller]\n"
                             "kind = \"sinusoid\"\namplitude_ms = 2.0\nfrequency = 0.1\noffset_ms = 10.0\n";
  Report("`ofbverify check GAINS --scenario S.toml --profile`", Time(repeats, 1, [&] {
           status = RunProcess({bin, "check", gains, "--scenario", scenario, "--profile"});
         }), 50e-3, "ms");
  if (status != 0) std::printf("    (unexpected exit status %d)\n", status);
  std::remove(scenario.c_str());
  Report("`ofbverify margin GAINS --delay-rate-max 2e-4`", Time(repeats, 1, [&] {
           status = RunProcess({bin, "margin", gains, "--delay-rate-max", "2e-4"});
         }), 1.0, "ms");
  Report("`ofbverify region --alpha 0.25:10:50 --k 10:400:50` (50 x 50)", Time(std::max(3, repeats / 3), 1, [&] {
           status = RunProcess({bin, "region", "--delay-max-ms", "12", "--delay-rate-max", "2e-4", "--alpha",
                                "0.25:10:50", "--k", "10:400:50"});
         }), 1.0, "ms");
  std::remove(gains.c_str());
  return 0;
}

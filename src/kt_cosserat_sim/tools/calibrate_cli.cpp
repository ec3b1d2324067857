#include "calibrate_cli.hpp"

#include "kt_common/output_file.hpp"
#include "kt_cosserat_sim/calibration_bag.hpp"
#include "kt_cosserat_sim/limb_description.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace kt_cosserat_sim {
namespace cli {
namespace {

using kt_common::cli::ArgParser;
using kt_common::cli::UsageError;

void stringFlag(ArgParser& parser, const std::string& flag, std::string& target) {
  parser.option(flag, kt_common::cli::nonEmpty(flag, [&target](const std::string& value) { target = value; }));
}

template <class Number, class Parse>
void numberFlag(ArgParser& parser, const std::string& flag, Number& target, Parse parse, Number lo, Number hi) {
  const auto refused = [flag, lo, hi](const std::string& value) {
    std::ostringstream out;
    out << flag << ": '" << value << "' is not a number in [" << lo << ", " << hi << "]";
    return out.str();
  };
  parser.option(
      flag,
      [&target, parse, lo, hi, refused](const std::string& value) {
        const auto number = parse(value);
        if (!number || !(*number >= lo && *number <= hi)) throw UsageError(refused(value));
        target = *number;
      },
      refused(""));
}

void addOwnFlags(ArgParser& parser, CalibrateOptions& o) {
  stringFlag(parser, "--csv", o.csv);
  stringFlag(parser, "--bag", o.bag);
  stringFlag(parser, "--tension-topic", o.tension_topic);
  stringFlag(parser, "--tip-topic", o.tip_topic);
  stringFlag(parser, "--out", o.out);
  stringFlag(parser, "--urdf-out", o.urdf_out);
  stringFlag(parser, "--report", o.report);
  stringFlag(parser, "--mount-frame", o.mount_frame);
  numberFlag(parser, "--settle", o.pairing.settle, kt_common::parseFiniteDouble, 0.0, 3600.0);
  numberFlag(parser, "--tension-tolerance", o.pairing.tolerance, kt_common::parseFiniteDouble, 0.0, 1000.0);
  numberFlag(parser, "--min-tips", o.pairing.min_tips, kt_common::parseInt, 1, 1000000);
  numberFlag(parser, "--threads", o.fit.threads, kt_common::parseInt, 1, 256);
  numberFlag(parser, "--max-iterations", o.fit.max_iterations, kt_common::parseInt, 1, 10000);
  numberFlag(parser, "--max-failed-fraction", o.fit.max_failed_fraction, kt_common::parseFiniteDouble, 0.0, 1.0);
  const auto listFlag = [&](const std::string& flag, const std::function<void(const std::string&)>& apply) {
    parser.option(flag, kt_common::cli::nonEmpty(flag, [flag, apply](const std::string& text) {
                    try {
                      apply(text);
                    } catch (const std::invalid_argument& e) {
                      throw UsageError(flag + ": " + e.what());
                    }
                  }));
  };
  listFlag("--fit", [&o](const std::string& text) { o.fit.fit = calibration::parseFitList(text); });
  listFlag("--loss", [&o](const std::string& text) { o.fit.loss = calibration::parseLoss(text); });
  parser.flag("--force", o.force);
}

bool fitsMount(const CalibrateOptions& o) {
  return std::find(o.fit.fit.begin(), o.fit.fit.end(), calibration::Parameter::kMount) != o.fit.fit.end();
}

std::string millimetres(double metres) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << metres * 1e3;
  return out.str();
}

void printStats(std::ostream& out, const char* label, const calibration::ResidualStats& s) {
  out << label << "mean " << millimetres(s.mean) << " mm, p95 " << millimetres(s.p95) << " mm, max "
      << millimetres(s.max) << " mm (" << s.count << " samples)\n";
}

void printValues(std::ostream& out, const calibration::CalibrationResult& r) {
  out << "fitted values (standard error; start; bounds):\n";
  for (const calibration::FittedValue& v : r.values) {
    out << "  " << std::left << std::setw(28) << v.key << std::right << std::setprecision(6) << v.value
        << (v.unit.empty() ? "" : " ") << v.unit << " +- " << std::setprecision(2) << v.standard_error
        << std::setprecision(6) << "  (start " << v.start;
    if (v.key.rfind("mount/", 0) != 0 && v.start != 0.0) out << ", x" << std::setprecision(5) << v.value / v.start;
    out << std::setprecision(6) << "; [" << v.lower << ", " << v.upper << "]" << (v.at_bound ? ", AT A BOUND" : "")
        << ")\n";
  }
}

void writeReport(std::ostream& out, const std::vector<calibration::Sample>& samples,
                 const calibration::CalibrationResult& r) {
  std::vector<double> before(samples.size(), NAN), after(samples.size(), NAN);
  std::vector<bool> used(samples.size(), false);
  for (std::size_t i = 0; i < r.used.size(); ++i) {
    used[r.used[i]] = true;
    before[r.used[i]] = r.errors_before[i];
    after[r.used[i]] = r.errors_after[i];
  }
  out << "sample,source,T1,T2,T3,T4,x,y,z,used,error_before_mm,error_after_mm\n" << std::setprecision(12);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const calibration::Sample& s = samples[k];
    const Eigen::Vector3d tip = s.has_tip ? s.tip : Eigen::Vector3d::Constant(NAN);
    out << k << ",\"" << s.where << "\"";
    for (int i = 0; i < kTendonCount; ++i) out << "," << s.tensions(i);
    out << "," << tip.x() << "," << tip.y() << "," << tip.z() << "," << (used[k] ? 1 : 0) << "," << before[k] * 1e3
        << "," << after[k] * 1e3 << "\n";
  }
}

}  // namespace

CalibrateArgs parseCalibrateArgs(const std::vector<std::string>& args) {
  CalibrateArgs result;
  CalibrateOptions& o = result.options;
  result.error = parseToolArgs(args, o.model, o.help, [&](ArgParser& parser) { addOwnFlags(parser, o); });
  if (!result.error.empty() || o.help) return result;
  if (o.csv.empty() == o.bag.empty()) {
    result.error = "give the samples with exactly one of --csv FILE and --bag FILE";
  } else if (o.fit.fit.empty()) {
    result.error = "--fit LIST is required (e.g. --fit youngs_modulus,tendon_offset_base,tendon_offset_tip)";
  } else if (!o.urdf_out.empty() && !fitsMount(o)) {
    result.error = "--urdf-out needs the mount in --fit";
  }
  return result;
}

std::string calibrateUsage(const std::string& program) {
  const CalibrateOptions defaults;
  const calibration::PairingOptions& pairing = defaults.pairing;
  const calibration::CalibrationOptions& fit = defaults.fit;
  std::ostringstream out;
  out << "usage: " << program << " (--csv FILE | --bag FILE) --fit LIST [options]\n"
      << "\n"
      << "Fits limb parameters to measured tips by bounded nonlinear least squares through the forward model\n"
      << "(Ceres Solver, Levenberg-Marquardt, central differences). Prints the progress per iteration, the fitted\n"
      << "values with standard errors and the tip errors before and after (mean, p95, max); writes the limb file.\n"
      << "\n"
      << "samples:\n"
      << "  --csv FILE             lines \"T1 T2 T3 T4 x y z\": tensions in N, tip in m (commas and/or blanks; '#'\n"
      << "                         comments; an optional header line)\n"
      << "  --bag FILE             a recording, paired quasi-statically: each hold of constant tensions gives one\n"
      << "                         sample, the mean of the tips from --settle after the change to the next change\n"
      << "  --tension-topic T      kt_msgs/TendonForces or sensor_msgs/JointState (effort of tendon1..tendon4)\n"
      << "                         (default " << defaults.tension_topic << ")\n"
      << "  --tip-topic T          geometry_msgs/PoseStamped or kt_msgs/LimbState (default " << defaults.tip_topic
      << ")\n"
      << "  --settle S             seconds after a tension change before tips count (default " << pairing.settle
      << ")\n"
      << "  --tension-tolerance N  a hold's tensions stay within N newtons of its first (default " << pairing.tolerance
      << ")\n"
      << "  --min-tips N           a hold with fewer settled tips gives no sample (default " << pairing.min_tips
      << ")\n"
      << "  Without the mount in --fit the tips must be in limb_base.\n"
      << "\n"
      << "fit:\n"
      << "  --fit LIST             comma-separated, from: youngs_modulus (bounds [0.1, 10] x start),\n"
      << "                         tendon_offset_base, tendon_offset_tip (from 0.1 x start to 0.98 x the section's\n"
      << "                         radius), density (the net weight with the fluid density fixed; [0.5, 2] x start),\n"
      << "                         tendon_friction (the tendons' capstan friction mu, in [0, 1]), mount (pose of\n"
      << "                         limb_base in the tips' frame, 6 unknowns: within 2 limb lengths and 1 rad of the\n"
      << "                         rigid alignment of the start limb's tips)\n"
      << "  With tendon_friction fitted, or a start limb with friction (--tendon-friction, the limb file), the shape\n"
      << "  depends on the history: the CSV's lines (the bag's holds, unsettled ones included) are taken as holds in\n"
      << "  time order from rest and replayed through one solver carrying the friction state. mu needs releases:\n"
      << "  a recording in which no tendon's tension falls " << calibration::kMinFrictionRelease
      << " N below an earlier value is refused (record\n"
      << "  pull-release cycles or a random walk of the tensions).\n"
      << "  --loss L               squared (default), huber:A or cauchy:A with A the tip error in metres where the\n"
      << "                         robust loss starts (e.g. huber:0.002); squared only with friction\n"
      << "  --threads N            threads evaluating the samples (with friction: the replays of a Jacobian)\n"
      << "                         (default " << fit.threads << ")\n"
      << "  --max-iterations N     Levenberg-Marquardt iterations (default " << fit.max_iterations << ")\n"
      << "  --max-failed-fraction F  share of the samples the start limb may fail to solve (dropped with a\n"
      << "                         warning; default " << fit.max_failed_fraction << ")\n"
      << "  Refused (exit 2): fewer than " << calibration::kSamplesPerParameter
      << " samples per unknown; a non-finite value, a negative or above\n"
      << "  max-tension tension, a tip beyond reach (not in metres, or in another frame without the mount); more\n"
      << "  failed solves than allowed; parameters the data do not determine (reciprocal condition number of the\n"
      << "  normalised Jacobian below " << calibration::kMinReciprocalCondition
      << "): the entangled parameters are printed instead of values.\n"
      << "\n"
      << "start limb (the file first, then the flags override it):\n"
      << modelFlagsHelp() << "\n"
      << "outputs (checked before the fit; never one of the inputs):\n"
      << "  --out FILE             the calibrated limb file (the start limb with the fitted values)\n"
      << "  --urdf-out FILE        with the mount fitted: a URDF of the mount (--mount-frame -> limb_base) and the\n"
      << "                         nominal shape, as limb_sim_node reads it\n"
      << "  --mount-frame NAME     the URDF's parent link (default: the bag's tip frame, else world)\n"
      << "  --report FILE          per-sample tensions, tips and tip errors before and after, CSV\n"
      << kt_common::forceFlagHelp() << "  --help                 print this help and exit\n"
      << "\n"
      << "exit status: 0 fitted, 1 usage error, 2 refused or failed (the reason on stderr).\n";
  return out.str();
}

std::string calibratedUrdf(const Eigen::Isometry3d& mount, double length, const std::string& parent) {
  if (parent == "limb_base" || parent == "limb_tip") {
    throw std::invalid_argument("the mount's parent link cannot be " + parent +
                                " (the tips were in the limb's own frame): name it with --mount-frame");
  }
  std::ostringstream xml;
  xml << std::setprecision(17) << "<?xml version=\"1.0\"?>\n"
      << "<!-- Written by kt_calibrate: the fitted mount (" << parent
      << " -> limb_base) and the nominal shape (limb_base -> limb_tip, floating: limb_sim_node publishes the solved\n"
      << "     tip). Frames and conventions as in kt_cosserat_sim/urdf/limb.urdf. -->\n"
      << "<robot name=\"kt_soft_limb\">\n"
      << "  <link name=\"" << parent << "\"/>\n"
      << "  <link name=\"limb_base\"/>\n"
      << "  <link name=\"limb_tip\"/>\n"
      << "  <joint name=\"limb_mount\" type=\"fixed\">\n"
      << "    <parent link=\"" << parent << "\"/>\n"
      << "    <child link=\"limb_base\"/>\n"
      << "    " << calibration::formatUrdfOrigin(calibration::toUrdfOrigin(mount)) << "\n"
      << "  </joint>\n"
      << "  <joint name=\"limb_nominal_shape\" type=\"floating\">\n"
      << "    <parent link=\"limb_base\"/>\n"
      << "    <child link=\"limb_tip\"/>\n"
      << "    <origin xyz=\"" << length << " 0 0\" rpy=\"0 0 0\"/>\n"
      << "  </joint>\n"
      << "</robot>\n";
  const limb_sim::LimbDescription read = limb_sim::parseLimbDescription(xml.str(), parent, "limb_base", "limb_tip");
  limb_sim::checkNominalShape(read, length);
  const double moved = (read.world_T_base.translation() - mount.translation()).norm();
  const double turned = Eigen::AngleAxisd(read.world_T_base.linear().transpose() * mount.linear()).angle();
  if (!(moved < 1e-9 && turned < 1e-9)) {
    std::ostringstream out;
    out << "the URDF's mount reads back " << moved << " m and " << turned << " rad from the fitted one";
    throw std::logic_error(out.str());
  }
  return xml.str();
}

namespace {

// The tool's output files (--out, --urdf-out, --report; empty where not asked for), each neither an input (the
// samples, the start limb file) nor another output.
std::vector<kt_common::OutputTarget> outputTargets(const CalibrateOptions& options) {
  const std::string input = options.csv.empty() ? options.bag : options.csv;
  const std::vector<std::string> outputs = {options.out, options.urdf_out, options.report};
  std::vector<kt_common::OutputTarget> targets;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    kt_common::OutputTarget t{outputs[k], options.force, {input}};
    if (!options.model.limb_path.empty()) t.inputs.push_back(options.model.limb_path);
    for (std::size_t other = 0; other < outputs.size(); ++other) {
      if (other != k && !outputs[other].empty()) t.other_outputs.push_back(outputs[other]);
    }
    targets.push_back(t);
  }
  return targets;
}

// The samples of the CSV file or of the bag's holds (with friction, the unsettled holds too: commands the limb went
// through, replayed without a residual); `tip_frame` gets the bag's tip frame. Throws SampleError.
std::vector<calibration::Sample> readSamples(const CalibrateOptions& options, std::ostream& err,
                                             std::string& tip_frame) {
  if (!options.csv.empty()) {
    std::ifstream file(options.csv);
    if (!file) throw calibration::SampleError(options.csv + ": cannot be read");
    return calibration::readSamplesCsv(file, options.csv);
  }
  const calibration::BagSeries series =
      calibration::readCalibrationBag(options.bag, options.tension_topic, options.tip_topic);
  const calibration::Pairing pairing = calibration::pairQuasiStatic(series.tensions, series.tips, options.pairing);
  err << "kt_calibrate: " << options.bag << ": " << series.tensions.size() << " tension and " << series.tips.size()
      << " tip messages (frame '" << series.tip_frame << "'), " << pairing.holds << " holds, " << pairing.samples.size()
      << " samples (" << pairing.holds_unsettled << " holds without " << options.pairing.min_tips << " tips after "
      << options.pairing.settle << " s)\n";
  if (pairing.samples.empty()) throw calibration::SampleError(options.bag + ": no hold gave a sample");
  tip_frame = series.tip_frame;
  return calibration::replaysInTimeOrder(options.model.effectiveLimb(), options.fit.fit) ? pairing.sequence
                                                                                         : pairing.samples;
}

// The fit's options with the warnings and the progress lines on `err`.
calibration::CalibrationOptions reportingOptions(const calibration::CalibrationOptions& options, std::ostream& err) {
  calibration::CalibrationOptions fit = options;
  fit.warning = [&err](const std::string& message) { err << "kt_calibrate: warning: " << message << '\n'; };
  fit.progress = [&err](const calibration::Progress& p) {
    err << "iteration " << std::setw(3) << p.iteration << ": cost " << std::setprecision(6) << p.cost
        << ", mean tip error " << millimetres(p.mean_tip_error) << " mm, " << std::fixed << std::setprecision(1)
        << p.seconds << " s" << std::defaultfloat << '\n';
  };
  return fit;
}

// What is fitted to what, before the fit.
void announceFit(const CalibrateOptions& options, const LimbFile& start, const calibration::CalibrationOptions& fit,
                 std::size_t measured, std::ptrdiff_t untipped, std::ostream& err) {
  err << "kt_calibrate: " << measured << " samples";
  if (untipped > 0) err << " and " << untipped << " unsettled holds replayed as commands";
  err << ", fitting";
  for (calibration::Parameter p : fit.fit) err << " " << calibration::toString(p);
  err << " (" << calibration::scalarCount(fit.fit) << " unknowns), " << fit.threads << " thread"
      << (fit.threads == 1 ? "" : "s") << '\n';
  if (calibration::replaysInTimeOrder(start, fit.fit)) {
    err << "kt_calibrate: tendon friction: the " << (options.csv.empty() ? "holds" : "lines")
        << " are replayed in time order from rest, the friction state carried from each to the next\n";
  }
}

void printResult(const calibration::CalibrationResult& result, std::size_t measured, const std::string& parent,
                 std::ostream& out) {
  printValues(out, result);
  printStats(out, "tip error before: ", result.before);
  printStats(out, "tip error after:  ", result.after);
  out << "samples: " << measured << " read, " << result.used.size() << " used, " << result.dropped.size()
      << " dropped (the start limb did not solve them)\n"
      << "reciprocal condition number of the normalised Jacobian: " << std::setprecision(3)
      << result.reciprocal_condition << "\n"
      << result.iterations << " iterations, " << std::fixed << std::setprecision(2) << result.seconds << " s; "
      << std::defaultfloat << result.termination << '\n';
  if (result.mount) {
    out << "mount (" << parent
        << " -> limb_base): " << calibration::formatUrdfOrigin(calibration::toUrdfOrigin(*result.mount)) << '\n';
  }
}

// The fitted limb file, the URDF and the report, where asked for. The URDF is made (and checked) before any file is
// written: a bad parent link leaves no half of the outputs. Throws.
void writeOutputs(const CalibrateOptions& options, const std::vector<kt_common::OutputTarget>& targets,
                  const std::vector<calibration::Sample>& samples, const calibration::CalibrationResult& result,
                  const std::string& parent, std::ostream& out) {
  const std::string urdf =
      options.urdf_out.empty() ? "" : calibratedUrdf(*result.mount, result.limb.model.geometry.length, parent);
  if (!options.out.empty()) {
    kt_common::writeOutputBytes(targets[0], toLimbYaml(result.limb));
    out << "wrote " << options.out << '\n';
  }
  if (!options.urdf_out.empty()) {
    kt_common::writeOutputBytes(targets[1], urdf);
    out << "wrote " << options.urdf_out << '\n';
  }
  if (!options.report.empty()) {
    kt_common::writeOutputStream(targets[2], [&](std::ostream& file) { writeReport(file, samples, result); });
    out << "wrote " << options.report << '\n';
  }
}

}  // namespace

int runCalibrate(const CalibrateOptions& options, std::ostream& out, std::ostream& err) {
  const std::vector<kt_common::OutputTarget> targets = outputTargets(options);
  for (const kt_common::OutputTarget& target : targets) {
    if (target.path.empty()) continue;
    if (auto problem = kt_common::outputProblem(target)) {
      err << "kt_calibrate: " << *problem << '\n';
      return 1;
    }
  }
  std::vector<calibration::Sample> samples;
  std::string tip_frame;
  try {
    samples = readSamples(options, err, tip_frame);
  } catch (const calibration::SampleError& e) {
    err << "kt_calibrate: " << e.what() << '\n';
    return 2;
  }

  const calibration::CalibrationOptions fit = reportingOptions(options.fit, err);
  const LimbFile start = options.model.effectiveLimb();
  const auto untipped = std::count_if(samples.begin(), samples.end(), [](const auto& s) { return !s.has_tip; });
  const std::size_t measured = samples.size() - static_cast<std::size_t>(untipped);
  announceFit(options, start, fit, measured, untipped, err);
  calibration::CalibrationResult result;
  try {
    result = calibration::calibrate(start, samples, fit);
  } catch (const calibration::CalibrationError& e) {
    err << "kt_calibrate: refused: " << e.what() << '\n';
    return 2;
  }
  const std::string parent = !options.mount_frame.empty() ? options.mount_frame
                             : !tip_frame.empty()         ? tip_frame
                                                          : "world";
  printResult(result, measured, parent, out);
  try {
    writeOutputs(options, targets, samples, result, parent, out);
  } catch (const std::exception& e) {
    err << "kt_calibrate: " << e.what() << '\n';
    return 2;
  }
  return 0;
}

}  // namespace cli
}  // namespace kt_cosserat_sim

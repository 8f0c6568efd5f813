// humanfit register: the registration pipeline (registration/registration.h) on one scan,
// or on every scan of a manifest (registration/batch.h), writing the output folder of
// registration_outputs.h per scan.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "commands.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "fit_config.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/atomic_file.h"
#include "humanfit/core/available_cores.h"
#include "humanfit/core/axis.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/registration/batch.h"
#include "humanfit/registration/batch_index.h"
#include "humanfit/registration/batch_lock.h"
#include "humanfit/registration/registration.h"
#include "humanfit/registration/registration_outputs.h"
#include "progress_printer.h"
#include "register_config.h"
#include "scan_file.h"

namespace humanfit::cli {
namespace {

struct RegisterArguments {
  std::string scan;
  std::string manifest;
  std::string output_directory;
  std::string model_path;
  std::string landmarks_file;
  std::string initial_file;
  std::string config_file;
  std::string pose_prior_file;
  std::string initialisation;  // empty: the config's, else spectral
  bool partial = false;
  bool whole = false;
  std::string up;  // empty: unknown
  bool no_refine = false;
  bool strict = false;
  bool no_preview = false;
  int subdivide = 0;
  std::optional<int> threads;  // default: kOneScanThreads, or 1 with --manifest
  std::optional<int> jobs;     // --manifest; default: the available cores divided by the threads
  std::string shard = "0/1";
};

// A scan file as the pipeline takes it: a mesh when the file has faces, else a point cloud
// (its normals kept when present).
TriangleMesh readScan(const std::string& path) {
  TriangleMesh scan;
  const PointCloud cloud = readScanFile(path, scan.faces);
  scan.vertices = cloud.points;
  scan.normals = cloud.normals;
  if (scan.numFaces() > 0) scan.colors = cloud.colors;
  return scan;
}

// One scan gets both cores of a 2-core machine. A batch defaults to one thread per scan and
// a scan per core: a registration's threads idle between its whole-fit work items, and on 2
// cores --jobs 2 --threads 1 registered 155-162 scans per hour against 150-152 for --jobs 1
// --threads 2 (bench_batch_throughput).
constexpr int kOneScanThreads = 2;

int threadsPerRegistration(const RegisterArguments& arguments) {
  if (arguments.threads) return *arguments.threads;
  return arguments.manifest.empty() ? kOneScanThreads : 1;
}

int batchJobs(const RegisterArguments& arguments) {
  if (arguments.jobs) return *arguments.jobs;
  return std::max(1, availableCores() / threadsPerRegistration(arguments));
}

RegistrationOptions registrationOptions(const RegisterArguments& arguments, const BodyModel& model) {
  RegistrationOptions options;
  if (!arguments.config_file.empty())
    applyRegistrationConfig(readJsonFile(arguments.config_file), arguments.config_file, options);
  if (!arguments.initialisation.empty()) options.initialisation = parseInitialisation(arguments.initialisation);
  if (arguments.partial) options.partial = PartialMode::Partial;
  if (arguments.whole) options.partial = PartialMode::Whole;
  if (!arguments.up.empty()) {
    const std::optional<Eigen::Vector3d> up = namedAxis(arguments.up);
    if (!up) throw Error("register: --up must be one of +X -X +Y -Y +Z -Z, not '" + arguments.up + "'");
    options.hypothesis.up = *up;
  }
  if (arguments.no_refine) options.refine = false;
  if (arguments.subdivide > 0) options.subdivision_levels = arguments.subdivide;
  options.num_threads = threadsPerRegistration(arguments);
  if (!arguments.landmarks_file.empty()) options.landmarks = readLandmarks(arguments.landmarks_file, model);
  if (!arguments.pose_prior_file.empty()) {
    const auto prior = std::make_shared<GaussianPosePrior>(readPosePriorJson(model, arguments.pose_prior_file));
    options.correspondence_fit.pose_prior = prior;
    options.chamfer_fit.pose_prior = prior;
  }
  if (!arguments.initial_file.empty())
    options.initial_fit = bodyParametersFromJson(model, readJsonFile(arguments.initial_file), arguments.initial_file);
  return options;
}

RegistrationOutputOptions outputOptions(const RegisterArguments& arguments) {
  RegistrationOutputOptions options;
  options.preview = !arguments.no_preview;
  return options;
}

void registerOne(const RegisterArguments& arguments, const RegistrationTemplate& model_template,
                 const RegistrationOptions& options) {
  const TriangleMesh scan = readScan(arguments.scan);
  ProgressPrinter printer;
  const RegistrationResult result = registerScan(model_template, scan, options, printer.callback());
  // Under the folder's lock, as a batch writes its folders: two runs into one OUTDIR write
  // one after the other, so the folder holds one run's whole set of files.
  const std::string& folder = arguments.output_directory;
  std::optional<FolderLock> lock = FolderLock::tryAcquire(folder);
  if (!lock) {
    std::cerr << "humanfit: " << folder << " is being written by " << folderLockHolder(folder)
              << "; waiting for it to finish\n";
    lock = FolderLock::acquire(folder);
  }
  removeAtomicWriteLeftovers(folder);
  const RegistrationPreviewOutcome preview =
      writeRegistrationOutputs(folder, model_template, scan, arguments.scan, result, outputOptions(arguments));
  char preview_note[64] = "";
  if (preview.written) std::snprintf(preview_note, sizeof preview_note, "preview.png (%.2f s), ", preview.file.seconds);
  if (!preview.error.empty()) std::cerr << "humanfit: warning: no preview.png: " << preview.error << "\n";
  std::cout << result.summary() << "wrote registered.ply, fitted.ply, params.json, correspondences.txt, error.ply, "
            << preview_note << "report.json to " << arguments.output_directory << "\n";
  if (result.check.status != RegistrationStatus::Ok) {
    std::cerr << "humanfit: warning: the registration is " << result.check.oneLine() << "\n";
    if (arguments.strict) {
      throw Error("--strict: the self-check says " + registrationStatusName(result.check.status) +
                  "; the outputs are in " + arguments.output_directory);
    }
  }
}

// Runs `write` (a write of one of OUTDIR's own files: index, summary) under OUTDIR's folder
// lock, which every writer of those files takes.
void writeInOutputRoot(const std::string& output_root, const std::function<void()>& write) {
  const FolderLock lock = FolderLock::acquire(output_root);
  write();
}

// Removes the unfinished files a killed writer of OUTDIR's own files left; under OUTDIR's
// lock, so none is a live writer's.
void removeOutputRootLeftovers(const std::string& output_root) {
  const FolderLock lock = FolderLock::acquire(output_root);
  removeAtomicWriteLeftovers(output_root);
}

void registerManifest(const RegisterArguments& arguments, const RegistrationTemplate& model_template,
                      const RegistrationOptions& options) {
  const Shard shard = parseShard(arguments.shard);
  const std::vector<BatchItem> items = selectShard(readManifest(arguments.manifest, arguments.output_directory), shard);
  BatchOptions batch;
  batch.jobs = batchJobs(arguments);
  batch.lock_output_dirs = true;
  batch.on_wait = [](const BatchItem& item, const std::string& holder) {
    std::cerr << "humanfit: " << item.output_dir << " is being written by " << holder
              << " (the same batch running twice?); coming back to " << item.scan_path << " after the other scans\n";
  };
  const BatchJob job = [&](const BatchItem& item) {
    const TriangleMesh scan = readScan(item.scan_path);
    const RegistrationResult result = registerScan(model_template, scan, options);
    writeRegistrationOutputs(item.output_dir, model_template, scan, item.scan_path, result, outputOptions(arguments));
    return registrationFields(result);
  };
  // A complete folder's record (time, check, distances) is read back from its report.json.
  const CompletionCheck complete = [](const BatchItem& item) -> std::optional<BatchRecord> {
    if (!registrationOutputsComplete(item.output_dir)) return std::nullopt;
    return registrationRecord(item.output_dir);
  };
  // OUTDIR/index.html, rewritten as each scan finishes (the callback runs one call at a
  // time). It is a view of the run: a failure to write it is a warning, and the scans go on.
  const std::string index_path = batchIndexPath(arguments.output_directory, shard);
  const std::string index_title =
      "humanfit register: " + arguments.manifest + (shard.count > 1 ? " (shard " + arguments.shard + ")" : "");
  std::vector<BatchIndexRow> index_rows;
  for (const BatchItem& item : items) index_rows.push_back(pendingIndexRow(item));
  removeOutputRootLeftovers(arguments.output_directory);
  std::string index_error;
  const auto writeIndex = [&] {
    try {
      writeInOutputRoot(arguments.output_directory, [&] { writeBatchIndexHtml(index_path, index_rows, index_title); });
      index_error.clear();
    } catch (const Error& error) {
      if (error.what() != index_error) std::cerr << "humanfit: warning: " << error.what() << "\n";
      index_error = error.what();
    }
  };
  writeIndex();
  const BatchItemCallback report = [&](const BatchItemResult& result, int done, int total) {
    for (BatchIndexRow& row : index_rows) {
      if (row.item.index == result.item.index) row = finishedIndexRow(result);
    }
    writeIndex();
    std::cerr << "[" << done << "/" << total << "] " << batchStatusName(result.status)
              << (result.resumed ? " (resumed) " : " ") << result.item.scan_path;
    if (!result.message.empty()) std::cerr << ": " << result.message;
    for (const auto& [key, value] : result.fields) {
      if (key == "check" && value != "ok") std::cerr << " (self-check: " << value << ")";
    }
    std::cerr << "\n";
  };
  std::cerr << "registering " << items.size() << (items.size() == 1 ? " scan, " : " scans, ") << batch.jobs
            << " at once (--jobs), " << options.num_threads << (options.num_threads == 1 ? " thread" : " threads")
            << " each (--threads)\n";
  const BatchSummary summary = runBatch(items, job, complete, batch, report);
  std::map<std::string, int> checks;
  for (const BatchItemResult& result : summary.results) {
    for (const auto& [key, value] : result.fields) {
      if (key == "check") ++checks[value];
    }
  }
  const std::string summary_path = batchSummaryPath(arguments.output_directory, shard);
  // The counts are printed even when the summary cannot be written (a full disk).
  std::string summary_error;
  try {
    writeInOutputRoot(arguments.output_directory, [&] { writeBatchSummaryCsv(summary_path, summary); });
  } catch (const Error& error) {
    summary_error = error.what();
  }
  std::cout << summary.registered << " registered, " << summary.resumed << " resumed (complete before this run), "
            << summary.failed << " failed; self-check: " << checks["ok"] << " ok, " << checks["suspect"] << " suspect, "
            << checks["failed"] << " failed; " << (summary_error.empty() ? "summary in " + summary_path : "no summary")
            << ", pictures in " << index_path << "\n";
  const std::string failures = std::to_string(summary.failed) + " of " + std::to_string(items.size()) + " scans failed";
  if (!summary_error.empty()) {
    throw Error(summary_error + " (the batch's summary; " + failures + ", their messages are above)");
  }
  if (summary.failed > 0) throw Error(failures + "; their messages are in " + summary_path);
  const int flagged = checks["suspect"] + checks["failed"];
  if (arguments.strict && flagged > 0) {
    throw Error("--strict: the self-check flagged " + std::to_string(flagged) + " of " + std::to_string(items.size()) +
                " registrations; see the check column of " + summary_path);
  }
}

void registerScans(const RegisterArguments& arguments) {
  if (arguments.scan.empty() == arguments.manifest.empty()) {
    throw Error("register: give either a SCAN or --manifest LIST.txt (not both, not neither)");
  }
  if (!arguments.manifest.empty() && (!arguments.landmarks_file.empty() || !arguments.initial_file.empty())) {
    throw Error("register: --landmarks and --initial belong to one scan; they cannot be used with --manifest");
  }
  const std::string model_path = modelPathOrDefault(arguments.model_path);
  const BodyModel model = loadBodyModel(model_path);
  const RegistrationOptions options = registrationOptions(arguments, model);
  const RegistrationTemplate model_template(model, options.spectral, options.extremities);
  if (arguments.manifest.empty()) {
    registerOne(arguments, model_template, options);
  } else {
    registerManifest(arguments, model_template, options);
  }
}

}  // namespace

void addRegisterCommand(CLI::App& app) {
  auto arguments = std::make_shared<RegisterArguments>();
  CLI::App* command = app.add_subcommand(
      "register",
      "Register a scan (mesh or point cloud, any orientation, metres/cm/mm/inches detected) to the body model: "
      "preprocess, find head/hands/feet, spectral map with a left/right check, fit the model, refine non-rigidly. "
      "Writes OUTDIR/registered.ply (model topology), fitted.ply, params.json, correspondences.txt (per scan "
      "vertex: face, barycentric coordinates, distance), error.ply (scan coloured blue 0 -> red >= 1 cm), "
      "preview.png (scan and registration side by side) and report.json (status ok/suspect/failed from a "
      "self-check with its reasons, timings, error statistics per stage; written last). With --manifest, every "
      "scan of LIST.txt "
      "(one path per line, # comments) into OUTDIR/<scan name>/, --jobs at once; complete folders are "
      "kept, so a rerun resumes (summary.csv keeps their figures, resumed yes); each scan's folder is locked while "
      "it is written, so a second process on the same OUTDIR leaves it alone; failures are listed in OUTDIR/summary.csv and make the exit status non-zero, the "
      "self-check of each scan is its check column; OUTDIR/index.html shows every scan's preview, worst first, "
      "rewritten as scans finish.");
  command->footer(std::string("--config FILE.json: ") + kRegistrationConfigHelp);
  command
      ->add_option("SCAN", arguments->scan,
                   std::string("Scan, a mesh or (a file without faces) a point cloud: ") + kReadFormats)
      ->check(CLI::ExistingFile);
  command->add_option("-o,--output", arguments->output_directory, "Output folder (created if missing)")->required();
  command->add_option("--model", arguments->model_path,
                      "Body model .npz (default: the build's default model or $HUMANFIT_MODEL)");
  command
      ->add_option("--landmarks", arguments->landmarks_file,
                   "Landmarks JSON {\"MODEL_VERTEX\": [x, y, z], ...} in the scan's coordinates: replaces the "
                   "automatic landmarks and the spectral map")
      ->check(CLI::ExistingFile);
  command
      ->add_option("--initial", arguments->initial_file,
                   "Initial fit (a params.json, metres): skips landmarks, spectral map and correspondence fit")
      ->check(CLI::ExistingFile);
  command->add_option(
      "--init", arguments->initialisation,
      "Initialisation: 'spectral' (FARM-style map, then canonical poses as further start hypotheses) or "
      "'alignment' (canonical poses only, each placed by a rotation search); default: the --config "
      "file's initialisation, else spectral");
  CLI::Option* partial = command->add_flag(
      "--partial", arguments->partial,
      "The scan shows part of a body (one depth view, cropped at the knees or waist, the back missing): no "
      "spectral map, and the body is pulled to the scan and judged only where the scan could have seen it. "
      "Without it, a scan whose normals face one way is taken as partial, and so is one whose first fit explains "
      "it while much of the body has no scan near it (report.json's partial says which and why)");
  command->add_flag("--whole", arguments->whole, "The scan shows the whole body: never taken as partial")
      ->excludes(partial);
  command->add_option("--up", arguments->up,
                      "The scan's up axis when known (+X -X +Y -Y +Z -Z; a depth camera held upright: its up): no "
                      "start hypothesis is placed upside down. Helps partial scans, whose shape alone leaves head "
                      "and feet ambiguous");
  command->add_flag("--no-refine", arguments->no_refine, "Stop after the model fit (registered.ply = fitted.ply)");
  command->add_flag(
      "--no-preview", arguments->no_preview,
      "Do not draw OUTDIR/preview.png (the scan and the registration from the front, side and back, the "
      "registration coloured blue 0 -> red >= 1 cm by distance to the scan, landmarks marked; its cost is "
      "in report.json)");
  command->add_flag("--strict", arguments->strict,
                    "Exit non-zero when the self-check calls a registration suspect or failed (the outputs are "
                    "still written; without --strict it is a warning)");
  command->add_flag("--subdivide", arguments->subdivide,
                    "Loop-subdivide the fitted mesh before refinement, for scans finer than the template "
                    "(--subdivide=2: twice; registered.ply then has the subdivided topology)");
  command
      ->add_option("--pose-prior", arguments->pose_prior_file,
                   "Pose prior JSON (humanfit model pose-prior) for the model fits instead of the hand-set default")
      ->check(CLI::ExistingFile);
  command->add_option("--config", arguments->config_file, "Option overrides as JSON (see below)")
      ->check(CLI::ExistingFile);
  command
      ->add_option("--threads", arguments->threads,
                   "Threads per registration (default 2; with --manifest 1, a scan per core being faster)")
      ->check(CLI::Range(1, 1024));
  command->add_option("--manifest", arguments->manifest, "Text file of scan paths, one per line (batch mode)")
      ->check(CLI::ExistingFile);
  command
      ->add_option("--jobs", arguments->jobs,
                   "Batch: scans registered at once (default: the cores this process may use divided by "
                   "--threads)")
      ->check(CLI::Range(1, 1024));
  command
      ->add_option("--shard", arguments->shard,
                   "Batch: I/N takes manifest entries I, I+N, I+2N, ... (0-based; e.g. Slurm's "
                   "$SLURM_ARRAY_TASK_ID/N)")
      ->capture_default_str();
  command->callback([arguments] { registerScans(*arguments); });
}

}  // namespace humanfit::cli

// Checkpoints of a run: after every stage the runner writes the whole specimen state (world, blackboard,
// results, curves, series, log) to <out>/checkpoint.h5, atomically; `creepdem run ... --resume` restores the
// last one and continues with the next stage. Stages draw from their own random streams (reseeded per stage),
// so a resumed run is bit-identical to an uninterrupted one. The granularity is the stage: a run killed in
// the middle of a stage redoes that stage from its start.
//
// The file is HDF5: a dataset "state" (bytes: the serialised state, in this build's layout) with attributes
// format_version, stages_done and pipeline (the resolved pipeline it belongs to: a checkpoint of another
// pipeline or another parameter set is refused).
#pragma once
#include <creepdem/stage_host.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace creepdem {

struct CheckpointMeta {
  size_t stages_done = 0;
  std::string pipeline;  // resolved YAML of the run
  std::string log_text;  // the run's log so far
  std::vector<std::pair<std::string, double>> stage_times;
};

void write_checkpoint(const std::filesystem::path& file, const StageHost& host, const CheckpointMeta& meta);

// The resolved pipeline (or specimen key) `file` was written for, without restoring anything. Throws Error
// naming the file when it is not a checkpoint or has no such record.
std::string checkpoint_pipeline(const std::filesystem::path& file);

// Restores `host` (built for the same pipeline) from `file`. Throws Error when the file is unreadable,
// of another format version, or of another pipeline than `expected_pipeline`.
CheckpointMeta read_checkpoint(const std::filesystem::path& file, StageHost& host, const std::string& expected_pipeline);

}  // namespace creepdem

#pragma once
// Training sequences on disk (DESIGN §2.6, §5.7): one ended track per line
// of a JSONL file, so that a model can be fitted on what any source of
// tracks observed — the detector on dataset runs, or a rung of the oracle
// ladder in the harness (`monofrontier suite --sequences-out DIR`), whose
// cue distributions differ from the real stages' and need their own model.
//
// Line format (one JSON object per line, keys in this order):
//   {"format":"monofrontier-sequence","version":2,"track":7,
//    "labels":[0,0,1,...],
//    "steps":[[floor_spread, flow_spread, valid, parallax, parallax_contrast,
//              floor_beyond, floor_side_max, top_height], ...]}
// one step per label; `valid` is 0 or 1; a cue that was not measured is
// null. Version 1 (before top_height: seven fields) is still read, its
// top_height not measured. The run is the file: a file's stem is its run name (the train /
// validation split hashes it, detector::IsValidationRun).

#include <string>
#include <vector>

#include "core/status.h"
#include "detector/crf_training.h"

namespace monofrontier::training {

// The JSONL text of `sequences` (track ids: `ids`, same length, or empty
// for 1, 2, ...). Byte-identical for the same input.
std::string FormatSequences(const std::vector<detector::TrainingSequence>& sequences,
                            const std::vector<int>& ids);

// Parses a file written by FormatSequences. Errors are located:
// "<path>:<line>: steps[3][0]: expected a number", "<path>:<line>: labels
// and steps differ in length (12 and 11)", "<path>:<line>: version: must be
// 1 or 2, got 3". Empty lines are skipped.
Result<std::vector<detector::TrainingSequence>> ParseSequences(const std::string& text,
                                                               const std::string& path);
// ReadFile + ParseSequences.
Result<std::vector<detector::TrainingSequence>> ReadSequencesFile(const std::string& path);

}  // namespace monofrontier::training

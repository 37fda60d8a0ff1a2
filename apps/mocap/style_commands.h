// The model subcommands' names, one-line summaries and places in `mocap --help`: one table for
// `mocap` (style_stubs.cpp, which hands them over to mocap-style) and mocap-style
// (cmd_style_*.cpp), so that the two cannot disagree.
#pragma once

namespace mocap_cli {

struct StyleCommand {
  const char* name;
  const char* summary;
  int order;
};

inline constexpr StyleCommand kTrainCommand{
    "train", "Train a model (svae, saae, model1, model2, adain) or a classifier on windows", 60};
inline constexpr StyleCommand kGenerateCommand{"generate",
                                               "Sample new windows from a trained model", 61};
inline constexpr StyleCommand kTransferCommand{
    "transfer", "Put the style of one clip (or a named style) on another", 62};
inline constexpr StyleCommand kClassifyCommand{
    "classify", "Label whole clips with a trained style or content classifier", 64};
inline constexpr StyleCommand kEvalCommand{
    "eval", "Evaluate trained models: likelihood, G2T/T2G, transfer, whole clips", 65};
inline constexpr StyleCommand kTuneCommand{
    "tune", "Choose a run's default transfer again, on whole validation clips", 63};
inline constexpr StyleCommand kStyleCommands[] = {kTrainCommand, kGenerateCommand, kTransferCommand,
                                                  kTuneCommand,  kClassifyCommand, kEvalCommand};

}  // namespace mocap_cli

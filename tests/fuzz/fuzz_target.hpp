#pragma once
// The entry point every fuzz target defines: libFuzzer's (built with -fsanitize=fuzzer when
// TRAJSWARM_FUZZ is on) and the replay driver's (replay_main.cpp, any compiler), which feeds it
// every file of a corpus directory. Returning 0 is all libFuzzer asks; a crash, a sanitizer
// report or an escaped exception is the finding.
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

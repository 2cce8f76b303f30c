// libFuzzer harness: viewer scripts (viewer::readScript), the JSON list of actions `brickray
// view --script` runs. A "tf2d" action's file is read by the parse: it may name tf2d.json,
// written beside the script from what follows kDataMarker.
#include <brickray/viewer/script.h>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray;
    using namespace brickray::fuzz;
    auto [script, tf2d] = splitAt(asText(data, size), kDataMarker);
    clearScratch();
    if (!tf2d.empty()) writeScratch("tf2d.json", tf2d);
    std::string path = writeScratch("script.json", script);
    // A relative tf2d name in the script resolves beside the script, in the scratch folder.
    expectOnlyErrors([&] {
        viewer::Script parsed = viewer::readScript(path);
        for (size_t i = 0; i < parsed.actions.size(); ++i) viewer::scriptContext(parsed, i);
    });
    return 0;
}

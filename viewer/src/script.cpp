// Scripts are checked whole before the first frame (unknown keys, wrong types, bad specs), so a
// mistake in action 7 is reported before actions 0-6 have spent minutes rendering.
#include <brickray/viewer/script.h>

#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include <brickray/core/error.h>
#include <brickray/core/json_file.h>
#include <brickray/core/transfer_function.h>

namespace brickray::viewer {
namespace {

using json = nlohmann::json;

const std::set<std::string> kKeys = {"orbit", "zoom",   "pan",  "reset",      "fit",
                                     "tf",    "tf2d",   "mode", "iso",        "method",
                                     "step",  "region", "wait", "screenshot", "window"};

struct ActionReader {
    const json& object;
    std::string context;           ///< "FILE: action N: "
    std::filesystem::path folder;  ///< the script's, against which input files resolve

    [[noreturn]] void fail(const std::string& message) const {
        throw InputError(context + message);
    }

    double number(const char* key) const {
        const json& v = object.at(key);
        if (!v.is_number()) fail(std::string("\"") + key + "\": expected a number");
        return v.get<double>();
    }
    std::string string(const char* key) const {
        const json& v = object.at(key);
        if (!v.is_string()) fail(std::string("\"") + key + "\": expected a string");
        return v.get<std::string>();
    }
    glm::dvec2 pair(const char* key) const {
        const json& v = object.at(key);
        if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
            fail(std::string("\"") + key + "\": expected [number, number]");
        return {v[0].get<double>(), v[1].get<double>()};
    }
    /// A file the action reads: a relative path is taken beside the script.
    std::string inputFile(const char* key) const {
        std::filesystem::path p = string(key);
        return p.is_absolute() ? p.string() : (folder / p).lexically_normal().string();
    }
    bool flag(const char* key) const {
        const json& v = object.at(key);
        if (!v.is_boolean()) fail(std::string("\"") + key + "\": expected true or false");
        return v.get<bool>();
    }
    /// Runs `parse` and turns its error (bad spec, missing file) into one with this context.
    template <typename Parse>
    auto checked(Parse&& parse) const {
        try {
            return parse();
        } catch (const Error& e) {
            fail(e.what());
        }
    }
};

void readCamera(const ActionReader& r, ScriptAction& a) {
    if (r.object.contains("orbit")) a.orbit = r.pair("orbit");
    if (r.object.contains("zoom")) {
        a.zoom = r.number("zoom");
        if (!(*a.zoom > 0.0)) r.fail("\"zoom\": expected a factor > 0");
    }
    if (r.object.contains("pan")) a.pan = r.pair("pan");
    if (r.object.contains("reset")) a.reset = r.flag("reset");
    if (r.object.contains("fit")) a.fit = r.flag("fit");
}

void readRendering(const ActionReader& r, ScriptAction& a) {
    if (r.object.contains("tf")) {
        a.tf = r.string("tf");
        if (a.tf->ends_with(".json")) a.tf = r.inputFile("tf");  // a preset file, not a spec
        r.checked([&] { return TransferFunction::parse(*a.tf); });
    }
    if (r.object.contains("tf2d")) {
        a.tf2d = r.inputFile("tf2d");
        r.checked([&] { return TransferFunction2D::readJson(*a.tf2d); });
    }
    if (r.object.contains("mode"))
        a.mode = r.checked([&] { return parseRenderMode(r.string("mode")); });
    if (r.object.contains("iso")) a.iso = r.number("iso");
    if (r.object.contains("method"))
        a.method = r.checked([&] { return parseSkipMethod(r.string("method")); });
    if (r.object.contains("step")) {
        a.step = r.number("step");
        if (!(*a.step > 0.0)) r.fail("\"step\": expected voxels > 0");
    }
    if (r.object.contains("region")) {
        double n = r.number("region");
        if (n != 4 && n != 8 && n != 16) r.fail("\"region\": expected 4, 8 or 16");
        a.region = int(n);
    }
}

void readControl(const ActionReader& r, ScriptAction& a) {
    if (r.object.contains("wait")) {
        const json& w = r.object["wait"];
        if (w.is_string() && w.get<std::string>() == "final")
            a.waitFinal = true;
        else if (w.is_number_integer() && w.get<int>() >= 0)
            a.waitFrames = w.get<int>();
        else
            r.fail("\"wait\": expected \"final\" or a number of frames");
    }
    if (r.object.contains("screenshot")) a.screenshot = r.string("screenshot");
    if (r.object.contains("window")) {
        if (!a.screenshot) r.fail("\"window\" belongs to a \"screenshot\" action");
        a.screenshotWindow = r.flag("window");
    }
}

}  // namespace

std::string scriptContext(const Script& script, size_t index) {
    return script.path + ": action " + std::to_string(index) + ": ";
}

Script readScript(const std::string& path) {
    json doc = readJsonFile(path, "script");
    if (!doc.is_object() || !doc.contains("actions") || !doc["actions"].is_array())
        throw InputError(path + ": expected {\"actions\": [...]}");
    Script script{path, {}};
    for (const json& object : doc["actions"]) {
        ActionReader r{object, scriptContext(script, script.actions.size()),
                       std::filesystem::path(path).parent_path()};
        if (!object.is_object() || object.empty())
            r.fail("expected an object such as {\"zoom\": 1.2}");
        for (const auto& item : object.items())
            if (!kKeys.count(item.key())) r.fail("unknown key \"" + item.key() + "\"");
        ScriptAction a;
        readCamera(r, a);
        readRendering(r, a);
        readControl(r, a);
        script.actions.push_back(std::move(a));
    }
    return script;
}

}  // namespace brickray::viewer

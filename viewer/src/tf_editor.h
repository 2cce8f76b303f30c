// The panel's transfer-function editors (private): a 1D opacity curve with colour stops over
// the value histogram, and 2D rectangles over the value x gradient-magnitude histogram. Each
// returns true when it changed the function, so that the viewer renders again.
#pragma once

#include <string>

#include <brickray/core/gl.h>
#include <brickray/core/transfer_function.h>
#include <brickray/raycast/transfer_function_2d.h>
#include <brickray/viewer/view_volume.h>

namespace brickray::viewer {

/// What the editors remember between frames (selection, drag, file fields, the histogram image).
struct TfEditorState {
    int selectedOpacity = -1, selectedColor = -1, selectedWidget = -1;
    int draggingOpacity = -1, draggingColor = -1;
    bool movingWidget = false, resizingWidget = false;
    std::string presetPath = "preset.json", tf2dPath = "tf2d.json", message;
    gl::Texture
        histogram2D;  ///< the value x gradient histogram as a grey image (made on first use)
};

bool editTransferFunction1D(TransferFunction& tf, const VolumeDesc& desc,
                            const VolumeHistograms& histograms, TfEditorState& state);
bool editTransferFunction2D(TransferFunction2D& tf, const VolumeDesc& desc,
                            const VolumeHistograms& histograms, TfEditorState& state);

/// A first 2D widget for a volume: its upper value range at larger gradients (its boundaries).
Tf2dWidget defaultWidget(const VolumeHistograms& histograms);

/// Writes `tf` as the JSON that TransferFunction2D::readJson reads (an unbounded gradient is
/// written by leaving "gradient" out). Throws IoError.
void writeTransferFunction2D(const TransferFunction2D& tf, const std::string& path);

}  // namespace brickray::viewer

// Labelled pose crops on disk, as users sort them: an image folder (one
// sub-folder per class) or a CSV of path,label. Torch-free.
//
// Class names are mapped onto doac's canonical poses with ParsePose
// ("Front_Left" -> "front-left"); any other name (e.g. "occluded",
// "negative") is an extra class: trained as its own output, never lateral.
#ifndef DOAC_TRAIN_DATASET_H_
#define DOAC_TRAIN_DATASET_H_

#include <cstdint>
#include <string>
#include <vector>

namespace doac {

struct LabeledImage {
  std::string path;   // image file
  std::string label;  // canonical pose name or normalised extra class name
};

struct PoseDataset {
  std::string source;  // the folder or CSV it came from (for messages)
  std::vector<LabeledImage> images;
};

// The outputs of a classifier: the 8 canonical poses in canonical order, then
// the extra classes (sorted). Training always has all 8 pose outputs so the
// classifier plugs into doac even when a pose is missing from the data.
struct ClassSet {
  std::vector<std::string> names;
  std::vector<std::string> extra;  // the non-pose names, also at the end of names

  int size() const { return static_cast<int>(names.size()); }
  // Index of a label, or -1.
  int IndexOf(const std::string& label) const;
  // The class a horizontally flipped image shows: MirrorPose for poses,
  // itself for extra classes.
  int Mirror(int index) const;
  bool IsLateral(int index) const;
};

// Canonical form of a class name: the pose name when ParsePose accepts it,
// else lower case with '-' separators. Throws doac::Error naming `where` when
// the name is empty or looks like a misspelt pose ("frontleft", "rigth").
std::string NormalizeLabel(const std::string& name, const std::string& where);

// An image folder (every sub-folder is a class; images are .jpg .jpeg .png
// .bmp .tif .tiff .webp) or a .csv file (path,label per line; paths relative
// to the CSV's folder; an optional "path,label" header; '#' comments).
// Throws doac::Error naming the file or folder for: a missing path, an empty
// class folder, a malformed CSV line, a missing or undecodable image file,
// a misspelt pose label.
PoseDataset LoadPoseDataset(const std::string& path);

// The image files (extensions as above) directly inside folder `dir`,
// sorted. Throws doac::Error naming `dir` when it is not a folder or holds
// no image.
std::vector<std::string> ListImages(const std::string& dir);

// The 8 poses plus every extra class found in `data`.
ClassSet ClassSetFor(const PoseDataset& data);
// A classifier's own class names (any order, any spelling ParsePose takes).
ClassSet ClassSetFromNames(const std::vector<std::string>& names);

// Label indices of every image in `classes`. Throws doac::Error naming the
// image when its label is not one of the classes.
std::vector<int> LabelIndices(const PoseDataset& data, const ClassSet& classes);

// A stratified split: about `val_fraction` of each class (at least one image
// when the class has two or more) goes to *val, the rest to *train.
void SplitDataset(const PoseDataset& all, double val_fraction, uint64_t seed, PoseDataset* train,
                  PoseDataset* val);

}  // namespace doac

#endif  // DOAC_TRAIN_DATASET_H_

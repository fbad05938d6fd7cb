// Where the photos to identify, and the photos of known individuals, come
// from. Each source is read whole and checked before anything is matched.
//
//   run folder        any folder holding captures/*.json (replay, sim, fly):
//                     each capture's full frame inside its box, its
//                     individual key and flank, read by export's ReadCaptures
//   COCO export       a `doac export --to coco` folder: annotations.json and
//                     images/; the individual is the annotation's tracking_id
//   Wildbook export   a `doac export --to wildbook` folder: wildbook-rows-*.json
//                     beside the images; the individual is the encounter
//                     (clientRowId, one per individual)
//   image folder      *.jpg / *.jpeg / *.png, each the animal's crop; named
//                     <individual>_<flank>_<anything>.jpg (flank a pose name
//                     or "any"). Gallery images must be named so; a query image
//                     named otherwise is its own individual of unknown flank.
#ifndef DOAC_IDENTIFY_PHOTOS_H_
#define DOAC_IDENTIFY_PHOTOS_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "identify/flank_group.h"

namespace doac {

struct Photo {
  std::string name;        // capture key, or the image's path
  std::string individual;  // individual key; the photo's name when unknown
  FlankGroup flank = FlankGroup::kAny;
  std::string image_path;  // the file to decode
  cv::Rect box;            // the animal inside it; empty = the whole image
};

// The photos of `paths` (run folders, capture records, image folders or
// image files), sorted by name, each once. Throws doac::Error naming the path
// when one holds no capture with an image, or naming the record that is
// damaged.
std::vector<Photo> ReadQueryPhotos(const std::vector<std::string>& paths);

// The photos of known individuals in `path` (a run folder, a COCO or Wildbook
// export, or an image folder). Throws doac::Error naming the path when it
// holds none, or the file that is damaged or misnamed.
std::vector<Photo> ReadGalleryPhotos(const std::string& path);

// "<individual>_<flank>_..." split; false when the stem names no flank.
bool ParsePhotoName(const std::string& stem, std::string* individual, FlankGroup* flank);

}  // namespace doac

#endif  // DOAC_IDENTIFY_PHOTOS_H_

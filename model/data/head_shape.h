#pragma once
// The smooth reference surfaces the head template is meshed on, and the curves its rims follow.
//
// The skin (scalp, face, ears, neck) is star-shaped from centre(): every skin point is centre() plus a
// direction times skinRadius(direction), a smooth function built from a rounded cranium, a narrower jaw, a
// neck cylinder, smooth bumps for the features and ears, and lids that wrap each eyeball. The mouth cavity
// is star-shaped from a point behind the lips: a rounded pocket whose front narrows into the inner lips.
// Millimetres; y up, the face looks along +z, +x is the subject's left. Eye 0 is the left eye (+x).
#include <array>
#include <vector>

#include "model/geometry/vec3d.h"

namespace n3dmm {

class HeadShape {
 public:
  HeadShape();

  static Vec3d centre();
  double skinRadius(Vec3d direction) const;  // direction of unit length
  Vec3d skinPoint(Vec3d direction) const { return centre() + direction * skinRadius(direction); }
  // Radial projection onto the skin.
  Vec3d projectToSkin(Vec3d p) const { return skinPoint(normalized(p - centre())); }
  // The skin point seen along +z at (x, y), for points on the front of the face.
  Vec3d frontSkinPoint(double x, double y) const;

  // Eyes: centres, the eyeball, and each eye opening's rims from the medial corner (t = 0) to the lateral
  // one (t = 1); both rims share the corners.
  static Vec3d eyeCentre(int eye);
  static double eyeballRadius();
  static double corneaBulge();
  static double corneaAngle();  // half-angle of the cornea's cap, radians
  static Vec3d lidRimPoint(int eye, bool upper, double t);
  // Whether a skin point lies in an eye opening (between the rims, seen from the eye centre).
  static bool insideEyeOpening(int eye, Vec3d p, double margin);

  // The mouth: the lips meet along the lip line at rest; the template is meshed with the lips parted by
  // lipGap(x) on each side of it, then closed. x runs over [-mouthHalfWidth(), mouthHalfWidth()].
  static double mouthHalfWidth();
  static double lipLineY(double x);
  static double lipGap(double x);
  Vec3d lipRimPoint(bool upper, double x) const;  // parted
  Vec3d mouthCentre() const { return mouthCentre_; }

  // The neck ends in one open rim at this height.
  static double neckBottomY();
  Vec3d neckRimPoint(double azimuth) const;  // azimuth about the vertical axis through centre(), 0 = +z

  static Vec3d jawHinge();

 private:
  double baseRadius(Vec3d d) const;
  Vec3d mouthCentre_;
};

// The mouth cavity's reference surface: a pocket star-shaped from cavityCentre(), passing through the lip
// line so that the inner lips continue the lips inwards.
class MouthCavityShape {
 public:
  explicit MouthCavityShape(const HeadShape& head);
  Vec3d cavityCentre() const { return centre_; }
  double radius(Vec3d direction) const;
  Vec3d project(Vec3d p) const { return centre_ + normalized(p - centre_) * radius(normalized(p - centre_)); }

 private:
  // The lip line seen from the centre, sampled by azimuth: elevation and distance.
  struct LipSample {
    double azimuth, elevation, distance;
  };
  std::vector<LipSample> lip_;
  Vec3d centre_;
  double ellipsoidRadius(Vec3d d) const;
};

}  // namespace n3dmm

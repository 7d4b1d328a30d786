// graspflow's perception algorithms: plain functions and options structs over
// organized clouds, free of the graph framework (they use only the parameter
// visitor interface of graspflow/params.h, so each options struct documents
// itself). Plug-in authors link graspflow::perception and include this.
//
//   cloud.h     range image -> organized cloud
//   ransac.h    most prominent plane, its span, curvature and orientation
//   support.h   the lowest horizontal level among points (a counter under a pot)
//   grid.h      connected components and morphology on the image grid
//   hull.h      2D convex hull
//   boxes.h     object boxes and the paper's two grasp points
//   tabletop.h  the tabletop analysis (objects on a plane, stacked supports)
//   handle.h    the pot-handle test and the handle's box
//   tracking.h  objects across frames: association and Kalman-filtered grasp points
#pragma once

#include "perception/boxes.h"
#include "perception/cloud.h"
#include "perception/grid.h"
#include "perception/handle.h"
#include "perception/hull.h"
#include "perception/ransac.h"
#include "perception/support.h"
#include "perception/tabletop.h"
#include "perception/tracking.h"

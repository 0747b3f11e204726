#pragma once
/// Umbrella header: everything a robot integrator links against.

#include "gco/types.hpp"
#include "gco/shapes.hpp"
#include "gco/preprocessing.hpp"
#include "gco/robot.hpp"
#include "gco/volume.hpp"
#include "gco/passage.hpp"
#include "gco/scene.hpp"
#include "gco/generalized_cylinder.hpp"
#include "gco/orientation.hpp"
#include "gco/planner.hpp"
#include "gco/transfer.hpp"
#include "gco/worksite.hpp"
#include "gco/demonstration_files.hpp"

/* vmrheo: umbrella header of the public API. */
#ifndef VMRHEO_VMRHEO_H
#define VMRHEO_VMRHEO_H
#include "vmrheo/status.h"
#include "vmrheo/sim.h"
#include "vmrheo/force.h"
#include "vmrheo/model.h"
#include "vmrheo/fit.h"
#include "vmrheo/table.h"
#include "vmrheo/plot.h"
#include "vmrheo/steady.h"
#include "vmrheo/stream.h"
#include "vmrheo/prepare.h"
#include "vmrheo/segment.h"
#include "vmrheo/point.h"
#include "vmrheo/flowcurve.h"
#include "vmrheo/oscillate.h"
#include "vmrheo/relax.h"
#include "vmrheo/rheometer.h"
#include "vmrheo/observe.h"
#include "vmrheo/picture.h"
#include "vmrheo/export.h"
#include "vmrheo/io.h"
#endif

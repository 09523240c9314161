#pragma once
// The parts of spinshear._core that live in their own files (module.cpp defines the module).
#include <pybind11/pybind11.h>

namespace spinshear::python {

/// The campaign functions of spinshear.Campaign (campaign.cpp): plan, status, run, merge and
/// the tables written to a folder, each on the library code of its subcommand.
void bind_campaign(pybind11::module_& m);

}  // namespace spinshear::python

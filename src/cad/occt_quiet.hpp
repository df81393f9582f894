// OpenCASCADE prints banners and transfer statistics through its default messenger (to stdout);
// the library never prints, so the messenger's console printers are removed once.
#pragma once

namespace sightline::cad {

/// Removes the console printers of OpenCASCADE's default messenger (once per process; safe to
/// call from several threads). OpenCASCADE's messenger is process-wide: this is the only global
/// state the stage touches.
void silence_opencascade();

}  // namespace sightline::cad

#pragma once
// VTK XML PolyData (.vtp, ASCII) for ParaView: particles as points (radius, velocity,
// id), the contact network as lines between particle centres (force magnitude, normal
// force) and the wall mesh as polygons (element id, force on the element).
#include <filesystem>

#include "sim/dem/engine.hpp"

namespace pdrig::sim::dem {

void write_particles_vtp(const Engine& e, const std::filesystem::path& file);
void write_contacts_vtp(const Engine& e, const std::filesystem::path& file);
void write_walls_vtp(const Engine& e, const std::filesystem::path& file);

}  // namespace pdrig::sim::dem

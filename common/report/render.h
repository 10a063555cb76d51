// Pictures of scenarios and episodes, and line charts of learning curves.
//   * Image: an RGB8 canvas with anti-aliased lines, circles and a star, written
//     as PNG through libpng's simplified API (no fonts: PNGs carry no text).
//   * RenderEpisode: the grid coloured by map-replica state like the paper's
//     Figure 1 (unknown light grey, obstacle black, visited once / twice / >= 3
//     times yellow / green / pink; walls no drone sensed in a darker grey so the
//     floor plan stays readable), each drone's path as a coloured polyline,
//     its start as a dot, the target as a red star and the signal section radii
//     (strong 1, moderate 3, weak 6 cells) as circles around it — every target
//     with several — or, with a field, free cells coloured by the received
//     strength. PNG or SVG by the file extension; the SVG adds a text legend.
//   * WriteLineChartSvg: several named (x, y) series on shared axes.
// Errors (unwritable file, unknown extension, empty series) throw
// std::invalid_argument naming the path. Not thread-safe per object.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/grid.h"

namespace uavloc {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

class Image {
 public:
  Image(int width, int height, Rgb background);
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb At(int x, int y) const;
  // Pixel rectangle [x0, x1) x [y0, y1), clipped.
  void FillRect(int x0, int y0, int x1, int y1, Rgb c);
  // Coordinates are in pixels, (0, 0) the top-left corner of the top-left pixel.
  void Line(double x0, double y0, double x1, double y1, double width, Rgb c);
  void Circle(double cx, double cy, double radius, double width, Rgb c);  // outline
  void Disc(double cx, double cy, double radius, Rgb c);
  void Star(double cx, double cy, double radius, Rgb c);  // five-pointed, filled
  // Drawing is limited to [x0, x1) x [y0, y1) until the next SetClip (the
  // whole image initially).
  void SetClip(int x0, int y0, int x1, int y1);
  // Throws std::invalid_argument when the file cannot be written.
  void WritePng(const std::string& path) const;

 private:
  // Blends c into pixel (x, y) with coverage alpha in [0, 1].
  void Blend(int x, int y, Rgb c, double alpha);
  int width_, height_;
  std::array<int, 4> clip_;   // x0, y0, x1, y1
  std::vector<uint8_t> rgb_;  // row-major, 3 bytes per pixel
};

// What one picture shows. `states` (CellState per cell, Grid::Index order) may
// be empty: StatesFromPaths then derives it.
struct EpisodeDrawing {
  const Scenario* scenario = nullptr;    // grid, target, starts (required)
  std::vector<std::vector<Cell>> paths;  // per drone, start first
  std::vector<uint8_t> states;
  std::vector<double> radii = {1, 3, 6};  // circles around the target, cells
  std::string title;                      // SVG only
  int cell_px = 0;                        // 0: fit the longer side into ~960 px
  // False: no star and no radii — `uavloc watch` draws what the wire carries,
  // and no message names the target cell.
  bool show_target = true;
  // Every target to draw (env.targets; radii around each); empty = scenario->target.
  std::vector<Cell> targets;
  // The received strength per cell in [0, 1] (Grid::Index order; env.radio's
  // field through walls, World::MeanSignalAt): free cells are then coloured
  // by it (none heard light grey, weak blue to strong red) instead of their
  // replica state. Empty = the replica states.
  std::vector<float> field;
  // env.links: pairs of drones (indices into paths) whose link was up at the
  // last step, drawn as thin dashed lines between the paths' last cells.
  std::vector<std::pair<int, int>> links;
};

// EpisodeDrawing::links from receivers' SensorReading::heard masks: the
// pairs (a < b) where either drone heard the other.
std::vector<std::pair<int, int>> LinkPairs(const std::vector<uint32_t>& heard);

// The merged replica a fully shared swarm ends with: visit counts of the path
// cells (starts count once) and the obstacles among their 8 neighbours.
std::vector<uint8_t> StatesFromPaths(const Grid& grid, const std::vector<std::vector<Cell>>& paths);

// Writes `path` as PNG (.png) or SVG (.svg), by extension (case-insensitive).
void RenderEpisode(const std::string& path, const EpisodeDrawing& drawing);
Image RenderEpisodeImage(const EpisodeDrawing& drawing);
std::string RenderEpisodeSvg(const EpisodeDrawing& drawing);

// Colour of a replica state in both formats, of an unsensed wall, and of drone d's path.
Rgb StateColour(uint8_t state);
Rgb HiddenWallColour();
Rgb DroneColour(int drone);
// Colour of a received strength s in [0, 1] (0: nothing heard).
Rgb FieldColour(float s);

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite points are skipped
};

// A line chart (e.g. success rate over env steps) as SVG: axes with ticks,
// one polyline per series, a legend. Throws std::invalid_argument if no
// series has a finite point or a series' x and y differ in length.
void WriteLineChartSvg(const std::string& path, const std::string& title,
                       const std::string& x_label, const std::vector<ChartSeries>& series,
                       const std::string& y_label = "");
std::string LineChartSvg(const std::string& title, const std::string& x_label,
                         const std::vector<ChartSeries>& series, const std::string& y_label = "");

}  // namespace uavloc

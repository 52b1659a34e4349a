// harness: drives the Verilated raybeat_top from a line protocol on stdin.
//   w ADDR DATA      register write (hex), one clock cycle
//   go [RECORDS]     start a frame, clock until it is done; prints
//                    "frame W H CYCLES REENTRIES ITER_SUM HITS TRIP\n" and W*H*3 bytes of RGB;
//                    with RECORDS, also writes "x y status iter depth rgb" per pixel (hex, raster
//                    order) to that file for bit-exact comparison with the software model
//   info             prints "info FRAC TRIP"
//   quit
// Errors are one line "error MESSAGE" on stdout; the harness keeps reading after them.
// The loop only clocks and snoops the pixel write port: no tracing, no per-cycle I/O.
#include "Vraybeat_top.h"
#include "verilated.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace {

struct Pixel {
  uint32_t status, iter, depth, rgb;
};

void tick(Vraybeat_top& top) {
  top.clk = 1;
  top.eval();
  top.clk = 0;
  top.eval();
}

void write_reg(Vraybeat_top& top, uint32_t addr, uint32_t data) {
  top.i_we = 1;
  top.i_addr = addr & 0x3f;
  top.i_data = data;
  tick(top);
  top.i_we = 0;
}

}  // namespace

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  auto top = std::make_unique<Vraybeat_top>();
  top->clk = 0;
  top->i_we = 0;
  top->eval();
  uint32_t width = 0, height = 0;
  const uint64_t max_cycles = std::getenv("RAYBEAT_SIM_MAX_CYCLES") ? std::strtoull(std::getenv("RAYBEAT_SIM_MAX_CYCLES"), nullptr, 10) : 400000000ull;
  std::vector<Pixel> px(640 * 480);
  std::vector<uint8_t> seen(640 * 480);
  std::vector<uint8_t> rgb;
  char line[512];
  while (std::fgets(line, sizeof line, stdin)) {
    char cmd[16] = {0};
    char path[400] = {0};
    unsigned addr = 0, data = 0;
    int n = std::sscanf(line, "%15s", cmd);
    if (n != 1) continue;
    if (!std::strcmp(cmd, "w")) {
      if (std::sscanf(line, "w %x %x", &addr, &data) != 2) { std::printf("error bad write: %s", line); std::fflush(stdout); continue; }
      if (addr == 1) width = data;
      if (addr == 2) height = data;
      write_reg(*top, addr, data);
    } else if (!std::strcmp(cmd, "go")) {
      bool records = std::sscanf(line, "go %399s", path) == 1;
      if (width == 0 || height == 0 || width > 640 || height > 480) {
        std::printf("error frame size %ux%u outside 1x1..640x480\n", width, height);
        std::fflush(stdout);
        continue;
      }
      std::fill(seen.begin(), seen.end(), 0);
      write_reg(*top, 0, 1);
      uint64_t c = 0;
      bool bad = false;
      while (!top->o_frame_done) {
        tick(*top);
        if (top->o_px_valid) {
          uint32_t x = top->o_px_x, y = top->o_px_y;
          if (x >= width || y >= height || seen[y * width + x]) { bad = true; continue; }
          seen[y * width + x] = 1;
          px[y * width + x] = Pixel{top->o_px_status, top->o_px_iter, top->o_px_depth, top->o_px_rgb};
        }
        if (++c > max_cycles) break;
      }
      if (c > max_cycles || bad) {
        std::printf("error %s\n", bad ? "pixel written twice or outside the frame" : "frame did not finish within the cycle limit");
        std::fflush(stdout);
        continue;
      }
      tick(*top);  // let the done pulse fall
      const size_t npx = size_t(width) * height;
      rgb.resize(npx * 3);
      for (size_t i = 0; i < npx; i++) {
        rgb[3 * i] = (px[i].rgb >> 16) & 0xff;
        rgb[3 * i + 1] = (px[i].rgb >> 8) & 0xff;
        rgb[3 * i + 2] = px[i].rgb & 0xff;
      }
      if (records) {
        FILE* f = std::fopen(path, "w");
        if (!f) { std::printf("error cannot write %s\n", path); std::fflush(stdout); continue; }
        for (size_t i = 0; i < npx; i++)
          std::fprintf(f, "%zx %zx %x %x %08x %06x\n", i % width, i / width, px[i].status, px[i].iter, px[i].depth, px[i].rgb);
        std::fclose(f);
      }
      std::printf("frame %u %u %u %u %u %u %u\n", width, height, top->o_cycles, top->o_reentries, top->o_iter_sum, top->o_hits, top->o_trip);
      std::fwrite(rgb.data(), 1, rgb.size(), stdout);
      std::fflush(stdout);
    } else if (!std::strcmp(cmd, "info")) {
      std::printf("info %d %u\n", FP_FRAC_INFO, top->o_trip);
      std::fflush(stdout);
    } else if (!std::strcmp(cmd, "quit")) {
      break;
    } else {
      std::printf("error unknown command %s\n", cmd);
      std::fflush(stdout);
    }
  }
  top->final();
  return 0;
}

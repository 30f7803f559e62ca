// The dashboard's plots, drawn with dygraphs (Debian's libjs-dygraphs, embedded into
// the daemon at build time, so the page needs no network): real axes with ticks, units
// and labels, legends, zoom (drag; double-click resets). The PSD plot has a log
// y axis, the measured PSD dashed and the simulated PSD of the open run's point solid
// (the convention of pdrig's reports), and dotted vertical lines at the gear-mesh
// harmonics k f_mesh, k = 1..3, of the run's speed.
'use strict';
const colourMeasured = '#1f4e9c', colourSimulated = '#c0392b';
const traceColours = ['#555555', '#1e8449', '#b9770e'];

function drawMeshLines(ctx, area, graph, meshHz) {
  if (!meshHz) return;
  const [lo, hi] = graph.xAxisRange();
  ctx.save();
  ctx.strokeStyle = '#888';
  ctx.fillStyle = '#444';
  ctx.setLineDash([2, 3]);
  ctx.font = '11px sans-serif';
  for (let k = 1; k <= 3; k++) {
    const f = k * meshHz;
    if (f < lo || f > hi) continue;
    const x = graph.toDomXCoord(f);
    ctx.beginPath();
    ctx.moveTo(x, area.y);
    ctx.lineTo(x, area.y + area.h);
    ctx.stroke();
    ctx.fillText(k + '×f_mesh', x + 3, area.y + 12);
  }
  ctx.restore();
}

/// PSD plot: update(freq, measured, simulated|null, meshHz|null).
function makePsdPlot(div, legend) {
  let graph = null, meshHz = null;
  return {
    get graph() { return graph; },
    update(freq, measured, simulated, mesh) {
      meshHz = mesh;
      const rows = [];
      for (let k = 1; k < freq.length; k++) {  // DC left out: nothing to see at 0 Hz
        const m = measured[k] > 0 ? measured[k] : null;
        const s = simulated && simulated[k] > 0 ? simulated[k] : null;
        rows.push([freq[k], m, s]);
      }
      if (!rows.length) return;
      if (!graph) {
        graph = new Dygraph(div, rows, {
          labels: ['frequency [Hz]', 'measured', 'simulated'],
          xlabel: 'frequency [Hz]', ylabel: 'PSD [(m/s²)²/Hz]', logscale: true,
          colors: [colourMeasured, colourSimulated],
          series: { measured: { strokePattern: Dygraph.DASHED_LINE, strokeWidth: 1.5 }, simulated: { strokeWidth: 2 } },
          legend: 'always', labelsDiv: legend, connectSeparatedPoints: false,
          axes: { y: { axisLabelWidth: 72 } }, xLabelHeight: 16, yLabelWidth: 16,
          underlayCallback: (ctx, area, g) => drawMeshLines(ctx, area, g, meshHz),
        });
      } else {
        graph.updateOptions({ file: rows });
      }
    },
  };
}

/// Time-trace plot of up to three axes: update(trace interleaved, axes, sampleRateHz).
function makeTracePlot(div, legend) {
  let graph = null, labels = '';
  return {
    get graph() { return graph; },
    update(trace, axes, rate) {
      const n = axes.length, frames = trace.length / n;
      if (!frames) return;
      const rows = [];
      for (let k = 0; k < frames; k++) {
        const row = [(k - frames + 1) / rate * 1000];
        for (let a = 0; a < n; a++) row.push(trace[k * n + a]);
        rows.push(row);
      }
      const l = ['time [ms]', ...axes];
      if (!graph || labels !== l.join()) {
        if (graph) graph.destroy();
        labels = l.join();
        graph = new Dygraph(div, rows, {
          labels: l, xlabel: 'time before now [ms]', ylabel: 'acceleration [m/s²]', colors: traceColours.slice(0, n),
          legend: 'always', labelsDiv: legend, axes: { y: { axisLabelWidth: 60 } }, xLabelHeight: 16, yLabelWidth: 16,
        });
      } else {
        graph.updateOptions({ file: rows });
      }
    },
  };
}

/* weldplace interactive cell view: moves the robot (and a positioner's workpiece) to the
   seam point the slider picks, from per-point frame poses computed in Python
   (weldplace.plots.view3d.view_figure). Needs plotly.js loaded before it. */
(function () {
  "use strict";

  // points v (flat x,y,z local) by pose T (flat: R row-major 9, then t 3) -> [xs, ys, zs]
  function place(T, v) {
    var n = v.length / 3, x = new Array(n), y = new Array(n), z = new Array(n);
    for (var i = 0; i < n; i++) {
      var a = v[3 * i], b = v[3 * i + 1], c = v[3 * i + 2];
      if (a === null) { x[i] = y[i] = z[i] = null; continue; }  // a gap between two seams
      x[i] = T[0] * a + T[1] * b + T[2] * c + T[9];
      y[i] = T[3] * a + T[4] * b + T[5] * c + T[10];
      z[i] = T[6] * a + T[7] * b + T[8] * c + T[11];
    }
    return [x, y, z];
  }

  function pose(frames, f) {
    return frames.slice(12 * f, 12 * f + 12);
  }

  window.weldplaceView = function (gd, D, ids) {
    var slider = document.getElementById(ids.slider);
    var label = document.getElementById(ids.label);
    var readout = document.getElementById(ids.readout);
    var colour = document.getElementById(ids.colour);
    var play = document.getElementById(ids.play);
    var current = D.start, timer = null;

    function text(k) {
      return D.seam ? gd.data[D.seam.trace].text[D.seam.index ? D.seam.index[k] : k] : "";
    }

    // the slider's label: the point, and on a part the seam it lies on (weld order)
    function where(k) {
      var all = String(k + 1) + " / " + String(D.n);
      if (!D.seams) return all;
      for (var s = D.seams.length - 1; s >= 0; s--) {
        var e = D.seams[s];
        if (k >= e.start) {
          return "seam " + String(s + 1) + " (" + e.label + "): point " + String(k - e.start + 1) +
            " / " + String(e.n) + " — " + all + " in weld order";
        }
      }
      return all;
    }

    // traces of the arm and the point marker: hidden where the robot cannot reach
    var arm = D.moving.filter(function (m) { return m.arm; }).map(function (m) { return m.trace; });
    if (D.marker) arm.push(D.marker.trace);

    function setPoint(k) {
      k = Math.round(+k);
      if (!isFinite(k)) return Promise.resolve(current);
      k = Math.max(0, Math.min(D.n - 1, k));
      current = k;
      if (slider) slider.value = String(k);
      if (label) label.textContent = where(k);
      var F = D.frames[k];
      if (!F) {
        if (readout) readout.innerHTML = text(k) + "<br><b>the robot cannot reach this point: " +
          "it is not drawn</b>";
        return Plotly.restyle(gd, {visible: false}, arm).then(function () { return k; });
      }
      if (readout) readout.innerHTML = text(k);
      var xs = [], ys = [], zs = [], idx = [], shown = [];
      var moving = D.moving.slice();
      if (D.seam) moving.push(D.seam);
      for (var m = 0; m < moving.length; m++) {
        var x = [], y = [], z = [], parts = moving[m].parts;
        for (var q = 0; q < parts.length; q++) {
          var p = place(pose(F, parts[q].frame), parts[q].v);
          x = x.concat(p[0]); y = y.concat(p[1]); z = z.concat(p[2]);
        }
        xs.push(x); ys.push(y); zs.push(z); idx.push(moving[m].trace);
      }
      if (D.marker) {
        var t = D.marker.tcp;
        xs.push([t[3 * k]]); ys.push([t[3 * k + 1]]); zs.push([t[3 * k + 2]]);
        idx.push(D.marker.trace);
      }
      for (var j = 0; j < idx.length; j++) shown.push(true);
      return Plotly.restyle(gd, {x: xs, y: ys, z: zs, visible: shown}, idx)
        .then(function () { return k; });
    }

    function setColour(key) {
      var c = D.colourings && D.colourings[key];
      if (!c) return Promise.resolve(null);
      D.colour = key;
      var vals = c.values.map(function (v) { return v === null ? NaN : v; });
      return Plotly.restyle(gd, {
        "marker.color": [vals], "line.color": [vals],
        "marker.colorscale": [c.colorscale], "line.colorscale": [c.colorscale],
        "marker.cmin": [c.cmin], "marker.cmax": [c.cmax],
        "line.cmin": [c.cmin], "line.cmax": [c.cmax],
        "marker.colorbar.title.text": [c.label]
      }, [D.seam.trace]).then(function () { return key; });
    }

    if (slider) {
      slider.max = String(D.n - 1);
      slider.addEventListener("input", function () { setPoint(slider.value); });
    }
    if (colour) colour.addEventListener("change", function () { setColour(colour.value); });
    if (play) {
      var playing = false;
      var step = function () {
        if (!playing) return;
        setPoint((current + 1) % D.n).then(function () { timer = setTimeout(step, 60); });
      };
      play.addEventListener("click", function () {
        playing = !playing;
        play.textContent = playing ? "pause" : "play";
        if (playing) step(); else clearTimeout(timer);
      });
    }
    setPoint(D.start);
    return {
      data: D,
      setPoint: setPoint,
      setColour: setColour,
      n: D.n,
      current: function () { return current; }
    };
  };
})();

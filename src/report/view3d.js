// ribbonfab's 3-D view: a canvas 2-D painter (faces sorted back to front each frame).
(function () {
  "use strict";
  function bytes(b64) {
    var s = atob(b64), u = new Uint8Array(s.length);
    for (var i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
    return u;
  }
  // Little-endian whatever the platform's order.
  function floats(b64) {
    var u = bytes(b64), d = new DataView(u.buffer), o = new Float32Array(u.length / 4);
    for (var i = 0; i < o.length; i++) o[i] = d.getFloat32(4 * i, true);
    return o;
  }
  function uints(b64) {
    var u = bytes(b64), d = new DataView(u.buffer), o = new Uint32Array(u.length / 4);
    for (var i = 0; i < o.length; i++) o[i] = d.getUint32(4 * i, true);
    return o;
  }

  function View(root) {
    var data = JSON.parse(root.querySelector("script[type='application/json']").textContent);
    var canvas = root.querySelector("canvas"), ctx = canvas.getContext("2d");
    var select = root.querySelector("select"), ghostBox = root.querySelector("input");
    var topLabel = root.querySelector(".top"), nameLabel = root.querySelector(".fieldname");
    var P = floats(data.positions), G = floats(data.flat), T = uints(data.faces);
    var C = data.fields.map(function (f) { return bytes(f.colours); });
    var nv = P.length / 3, nf = T.length / 3;
    // Centre and radius of the shape and the ghost together, so both stay in view.
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    [P, G].forEach(function (A) {
      for (var i = 0; i < A.length; i++) {
        var k = i % 3;
        if (A[i] < lo[k]) lo[k] = A[i];
        if (A[i] > hi[k]) hi[k] = A[i];
      }
    });
    var c = [0, 1, 2].map(function (k) { return 0.5 * (lo[k] + hi[k]); });
    var radius = Math.max(1e-9, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
    var state = {}, field = 0, ghost = true;
    function reset() { state.yaw = -0.5; state.pitch = 0.95; state.zoom = 1; }
    reset();
    var X = new Float32Array(nv), Y = new Float32Array(nv), Z = new Float32Array(nv);
    var depth = new Float32Array(nf), order = new Uint32Array(nf);

    // Turn about z (yaw), then tilt about the screen's x axis (pitch); screen y points down.
    function project(A, w, h) {
      var cy = Math.cos(state.yaw), sy = Math.sin(state.yaw);
      var cp = Math.cos(state.pitch), sp = Math.sin(state.pitch);
      var s = state.zoom * 0.48 * Math.min(w, h) / radius;
      for (var i = 0; i < A.length / 3; i++) {
        var x = A[3 * i] - c[0], y = A[3 * i + 1] - c[1], z = A[3 * i + 2] - c[2];
        var x1 = cy * x - sy * y, y1 = sy * x + cy * y;
        var y2 = cp * y1 - sp * z, z2 = sp * y1 + cp * z;
        X[i] = w / 2 + s * x1;
        Y[i] = h / 2 - s * y2;
        Z[i] = z2;
      }
    }

    function drawGhost(w, h) {
      project(G, w, h);
      ctx.beginPath();
      for (var f = 0; f < nf; f++) {
        var a = T[3 * f], b = T[3 * f + 1], d = T[3 * f + 2];
        ctx.moveTo(X[a], Y[a]); ctx.lineTo(X[b], Y[b]); ctx.lineTo(X[d], Y[d]); ctx.closePath();
      }
      // One fill of the union: overlapping faces do not darken each other.
      ctx.fillStyle = "rgba(120,120,120,0.22)";
      ctx.fill("nonzero");
    }

    function drawShape(w, h) {
      project(P, w, h);
      for (var f = 0; f < nf; f++) {
        order[f] = f;
        depth[f] = Z[T[3 * f]] + Z[T[3 * f + 1]] + Z[T[3 * f + 2]];
      }
      // Far faces first: the eye looks down the screen's -z.
      var idx = Array.prototype.slice.call(order);
      idx.sort(function (p, q) { return depth[p] - depth[q] || p - q; });
      var col = C[field];
      ctx.lineWidth = 0.6;
      ctx.lineJoin = "round";
      for (var j = 0; j < nf; j++) {
        var g = idx[j], a = T[3 * g], b = T[3 * g + 1], d = T[3 * g + 2];
        var ux = X[b] - X[a], uy = Y[b] - Y[a], uz = Z[b] - Z[a];
        var vx = X[d] - X[a], vy = Y[d] - Y[a], vz = Z[d] - Z[a];
        var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        var len = Math.hypot(nx, ny, nz) || 1;
        // Lit from the viewer and a little above, both sides alike (a sheet has two).
        var shade = 0.5 + 0.5 * Math.abs((0.9 * nz - 0.3 * ny) / len);
        var r = Math.round(col[3 * g] * shade), gg = Math.round(col[3 * g + 1] * shade);
        var bb = Math.round(col[3 * g + 2] * shade);
        var style = "rgb(" + r + "," + gg + "," + bb + ")";
        ctx.beginPath();
        ctx.moveTo(X[a], Y[a]); ctx.lineTo(X[b], Y[b]); ctx.lineTo(X[d], Y[d]); ctx.closePath();
        ctx.fillStyle = style; ctx.strokeStyle = style;
        ctx.fill(); ctx.stroke();
      }
    }

    var pending = false;
    function draw() {
      pending = false;
      var w = canvas.width, h = canvas.height;
      ctx.fillStyle = "#ffffff";
      ctx.fillRect(0, 0, w, h);
      if (ghost) drawGhost(w, h);
      drawShape(w, h);
      topLabel.textContent = data.fields[field].top + " (98th percentile)";
      nameLabel.textContent = data.fields[field].label;
    }
    function redraw() {
      if (!pending) { pending = true; window.requestAnimationFrame(draw); }
    }

    var pointers = {}, pinch = 0;
    function count() { return Object.keys(pointers).length; }
    function spread() {
      var k = Object.keys(pointers), a = pointers[k[0]], b = pointers[k[1]];
      return Math.hypot(a.x - b.x, a.y - b.y);
    }
    canvas.style.touchAction = "none";
    canvas.addEventListener("pointerdown", function (e) {
      pointers[e.pointerId] = { x: e.clientX, y: e.clientY };
      if (count() === 2) pinch = spread();
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointermove", function (e) {
      var p = pointers[e.pointerId];
      if (!p) return;
      if (count() === 1) {
        state.yaw += 0.01 * (e.clientX - p.x);
        state.pitch = Math.max(-3.1, Math.min(3.1, state.pitch + 0.01 * (e.clientY - p.y)));
      }
      p.x = e.clientX; p.y = e.clientY;
      if (count() === 2) {
        var s = spread();
        if (pinch > 0) state.zoom = Math.max(0.2, Math.min(20, state.zoom * s / pinch));
        pinch = s;
      }
      redraw();
    });
    function up(e) { delete pointers[e.pointerId]; pinch = 0; }
    canvas.addEventListener("pointerup", up);
    canvas.addEventListener("pointercancel", up);
    canvas.addEventListener("wheel", function (e) {
      e.preventDefault();
      state.zoom = Math.max(0.2, Math.min(20, state.zoom * Math.exp(-0.0015 * e.deltaY)));
      redraw();
    }, { passive: false });
    select.addEventListener("change", function () { field = +select.value; redraw(); });
    ghostBox.addEventListener("change", function () { ghost = ghostBox.checked; redraw(); });
    root.querySelector("button").addEventListener("click", function () { reset(); redraw(); });
    draw();
  }

  var roots = document.querySelectorAll("div.view3d");
  for (var i = 0; i < roots.length; i++) View(roots[i]);
})();

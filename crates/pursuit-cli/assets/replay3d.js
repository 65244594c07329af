// The report's replay of 3-D games: plain JavaScript, no libraries. The games are the JSON in
// <script id="replay3d-data">: [{title, width, height, depth, obstacles: [[x, y, z, w, h, d]],
// agents: [id], positions: [[[x, y, z] per agent] per step], labels: [[label per pursuer...,
// cooperative per pair of pursuers] per step], outcome, and with more than one pair, pairs].
// The view is a perspective one as in the report's pictures (pursuit_plot::render3d): z up, a
// shaded floor, each path's shadow on it and a drop line from each agent to it, discs sized by
// their distance from the eye. Dragging on the view turns it (left-right around the vertical
// axis, up-down to look from higher or lower); "reset view" turns it back. The step controls
// and the self-test are replay-controls.js's; this file adds to the self-test a drag, which
// must turn the view by what it says and keep the step and every disc where the new view puts
// it, and reset view, which must give back the frame before the drag (data-selftest-3d).
(function () {
  "use strict";
  var root = document.getElementById("replay3d");
  if (!root) {
    return;
  }
  var games = JSON.parse(document.getElementById("replay3d-data").textContent);
  var canvas = root.querySelector("canvas");
  var ctx = canvas.getContext("2d");
  // The view of the pictures: turned -0.55 rad around z, looking down 0.5 rad, the eye 2.4
  // view diagonals from the centre.
  var YAW = -0.55;
  var PITCH = 0.5;
  var view = { yaw: YAW, pitch: PITCH };

  // The box of cells shown: the grid, grown to show any agent that left it.
  function bounds(game) {
    var lo = [0, 0, 0];
    var hi = [game.width - 1, game.height - 1, game.depth - 1];
    game.positions.forEach(function (step) {
      step.forEach(function (p) {
        for (var i = 0; i < 3; i++) {
          lo[i] = Math.min(lo[i], p[i]);
          hi[i] = Math.max(hi[i], p[i]);
        }
      });
    });
    return { lo: lo, hi: hi };
  }

  // The camera of game `game` under the current view: project(p) gives [x, y, size, depth].
  function camera(game) {
    var b = bounds(game);
    var a = b.lo.map(function (v) { return v - 0.5; });
    var c = b.hi.map(function (v) { return v + 0.5; });
    var centre = [(a[0] + c[0]) / 2, (a[1] + c[1]) / 2, (a[2] + c[2]) / 2];
    var radius = Math.sqrt(Math.pow(c[0] - a[0], 2) + Math.pow(c[1] - a[1], 2) + Math.pow(c[2] - a[2], 2)) / 2;
    var distance = 2.4 * 2 * radius;
    // The box fits whichever way it is turned (its enclosing sphere, seen from 2.4 diagonals,
    // would at 0.5: the corners of a box stay inside it).
    var scale = 0.6 * Math.min(canvas.width, canvas.height) * (distance - radius) / radius;
    var sy = Math.sin(view.yaw), cy = Math.cos(view.yaw);
    var sp = Math.sin(view.pitch), cp = Math.cos(view.pitch);
    return {
      lo: a,
      hi: c,
      project: function (p) {
        var q = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
        var right = cy * q[0] - sy * q[1];
        var ahead = sy * q[0] + cy * q[1];
        var depth = distance + ahead * cp - q[2] * sp;
        var up = ahead * sp + q[2] * cp;
        return [canvas.width / 2 + scale * right / depth, canvas.height / 2 - scale * up / depth, distance / depth, depth];
      },
    };
  }

  // Agent a's disc at step s: its centre, radius and depth (the offset of the pictures keeps
  // agents on one cell apart).
  function disc(game, cam, s, a) {
    var n = game.agents.length;
    var off = (a - (n - 1) / 2) * 0.08;
    var p = game.positions[s][a];
    var v = cam.project([p[0] + off, p[1] + off, p[2]]);
    return { x: v[0], y: v[1], r: 9 * Math.max(0.5, Math.min(2, v[2])), depth: v[3] };
  }

  function line(cam, from, to) {
    var a = cam.project(from);
    var b = cam.project(to);
    ctx.beginPath();
    ctx.moveTo(a[0], a[1]);
    ctx.lineTo(b[0], b[1]);
    ctx.stroke();
  }

  function draw(game, t) {
    var cam = camera(game);
    var lo = cam.lo, hi = cam.hi, floor = lo[2];
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    // The floor and its grid.
    ctx.fillStyle = "#ececec";
    ctx.beginPath();
    [[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]].forEach(function (c, i) {
      var v = cam.project([c[0], c[1], floor]);
      if (i === 0) { ctx.moveTo(v[0], v[1]); } else { ctx.lineTo(v[0], v[1]); }
    });
    ctx.closePath();
    ctx.fill();
    ctx.strokeStyle = "#d0d0d0";
    ctx.lineWidth = 1;
    for (var x = lo[0]; x <= hi[0] + 1e-9; x++) { line(cam, [x, lo[1], floor], [x, hi[1], floor]); }
    for (var y = lo[1]; y <= hi[1] + 1e-9; y++) { line(cam, [lo[0], y, floor], [hi[0], y, floor]); }
    // The grid's box.
    var box = [[-0.5, -0.5, -0.5], [game.width - 0.5, game.height - 0.5, game.depth - 0.5]];
    ctx.strokeStyle = "#6e6e6e";
    ctx.lineWidth = 1.5;
    for (var k = 0; k < 8; k++) {
      for (var axis = 0; axis < 3; axis++) {
        if ((k >> axis) & 1) { continue; }
        var from = [0, 1, 2].map(function (i) { return box[(k >> i) & 1][i]; });
        var to = from.slice();
        to[axis] = box[1][axis];
        line(cam, from, to);
      }
    }
    // The axes' names at the far ends of the box's edges from its origin corner.
    ctx.fillStyle = "#333333";
    ctx.font = "bold 15px sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    [["x", [box[1][0] + 0.7, box[0][1], box[0][2]]], ["y", [box[0][0], box[1][1] + 0.7, box[0][2]]], ["z", [box[0][0], box[0][1], box[1][2] + 0.7]]].forEach(function (axis) {
      var v = cam.project(axis[1]);
      ctx.fillText(axis[0], v[0], v[1]);
    });
    // Obstacles: every face of every box, farthest first, half transparent.
    var faces = [];
    game.obstacles.forEach(function (o) {
      var b0 = [o[0] - 0.5, o[1] - 0.5, o[2] - 0.5];
      var b1 = [b0[0] + o[3], b0[1] + o[4], b0[2] + o[5]];
      var bx = [b0, b1];
      for (var axis = 0; axis < 3; axis++) {
        for (var side = 0; side < 2; side++) {
          var i = (axis + 1) % 3, j = (axis + 2) % 3;
          var quad = [[0, 0], [1, 0], [1, 1], [0, 1]].map(function (uv) {
            var c = [0, 0, 0];
            c[axis] = bx[side][axis];
            c[i] = bx[uv[0]][i];
            c[j] = bx[uv[1]][j];
            return cam.project(c);
          });
          var depth = quad.reduce(function (s, v) { return s + v[3]; }, 0) / 4;
          faces.push({ depth: depth, quad: quad });
        }
      }
    });
    faces.sort(function (p, q) { return q.depth - p.depth; });
    faces.forEach(function (f) {
      ctx.beginPath();
      f.quad.forEach(function (v, i) { if (i === 0) { ctx.moveTo(v[0], v[1]); } else { ctx.lineTo(v[0], v[1]); } });
      ctx.closePath();
      ctx.fillStyle = "rgba(140, 140, 140, 0.45)";
      ctx.fill();
      ctx.strokeStyle = "#646464";
      ctx.lineWidth = 1;
      ctx.stroke();
    });
    // Trails up to the step shown: the shadow on the floor, then the path.
    var n = game.agents.length;
    for (var a = 0; a < n; a++) {
      var off = (a - (n - 1) / 2) * 0.08;
      ctx.strokeStyle = pursuitReplay.colour(game, a);
      for (var pass = 0; pass < 2; pass++) {
        ctx.globalAlpha = pass === 0 ? 0.25 : 0.55;
        ctx.lineWidth = pass === 0 ? 2 : 3;
        ctx.beginPath();
        for (var s = 0; s <= t; s++) {
          var p = game.positions[s][a];
          var v = cam.project([p[0] + off, p[1] + off, pass === 0 ? floor : p[2]]);
          if (s === 0) { ctx.moveTo(v[0], v[1]); } else { ctx.lineTo(v[0], v[1]); }
        }
        ctx.stroke();
      }
      ctx.globalAlpha = 1;
      // The drop line from the agent to the floor.
      var q = game.positions[t][a];
      ctx.setLineDash([5, 4]);
      ctx.lineWidth = 1;
      line(cam, [q[0] + off, q[1] + off, q[2]], [q[0] + off, q[1] + off, floor]);
      ctx.setLineDash([]);
    }
    // The agents, farthest first, each named beside its disc.
    var order = [];
    for (var b = 0; b < n; b++) { order.push(b); }
    var discs = order.map(function (a) { return disc(game, cam, t, a); });
    order.sort(function (p, q) { return discs[q].depth - discs[p].depth; });
    order.forEach(function (a) {
      var d = discs[a];
      ctx.fillStyle = pursuitReplay.colour(game, a);
      ctx.beginPath();
      ctx.arc(d.x, d.y, d.r, 0, 2 * Math.PI);
      ctx.fill();
      ctx.font = "bold 13px sans-serif";
      ctx.textAlign = "left";
      ctx.textBaseline = "bottom";
      ctx.fillText(a === n - 1 ? "E" : "P" + (a + 1), d.x + d.r * 0.8, d.y - d.r * 0.8);
    });
  }

  // A point inside each agent's disc that no nearer disc (or its name) overlaps, below the
  // disc's centre (the name is up and right of it).
  function samples(game, t) {
    var cam = camera(game);
    var n = game.agents.length;
    var out = [];
    for (var a = 0; a < n; a++) {
      var d = disc(game, cam, t, a);
      var hidden = false;
      for (var b = 0; b < n; b++) {
        var o = disc(game, cam, t, b);
        var nearer = o.depth < d.depth || (o.depth === d.depth && b > a);
        hidden = hidden || (b !== a && nearer && Math.hypot(o.x - d.x, o.y - d.y) < o.r + d.r * 0.5 + 14);
      }
      if (!hidden) {
        out.push({ agent: a, x: d.x, y: d.y + d.r * 0.4, colour: pursuitReplay.colour(game, a) });
      }
    }
    return out;
  }

  // A drag turns the view by what it says, keeps the step, and reset view turns it back.
  function selftest(check) {
    function pointer(type, x, y, target) {
      var r = canvas.getBoundingClientRect();
      target.dispatchEvent(new PointerEvent(type, { clientX: r.left + x, clientY: r.top + y, bubbles: true, pointerId: 1 }));
    }
    pointer("pointerdown", 200, 200, canvas);
    pointer("pointermove", 260, 220, window);
    pointer("pointerup", 260, 220, window);
    if (Math.abs(view.yaw - (YAW + 0.6)) > 1e-9 || Math.abs(view.pitch - (PITCH + 0.2)) > 1e-9) {
      check.problems.push(check.title + ": a drag of (60, 20) pixels turned the view to " + view.yaw + ", " + view.pitch);
    }
    if (canvas.toDataURL() === check.frame) {
      check.problems.push(check.title + ": turning the view did not change the frame");
    }
    check.expect("after turning the view", check.step);
    root.querySelector("[data-do=reset]").click();
    if (canvas.toDataURL() !== check.frame) {
      check.problems.push(check.title + ": reset view did not restore the frame");
    }
  }

  var controls = pursuitReplay(root, games, { draw: draw, samples: samples, selftest: selftest }, "3d");

  // Turning the view: a drag of one pixel turns it by 0.01 rad, the height kept between
  // looking almost level and almost straight down.
  var drag = null;
  canvas.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY };
    e.preventDefault();
  });
  window.addEventListener("pointermove", function (e) {
    if (drag === null) {
      return;
    }
    view.yaw += (e.clientX - drag.x) * 0.01;
    view.pitch = Math.max(0.05, Math.min(1.5, view.pitch + (e.clientY - drag.y) * 0.01));
    drag = { x: e.clientX, y: e.clientY };
    controls.redraw();
  });
  window.addEventListener("pointerup", function () { drag = null; });
  root.querySelector("[data-do=reset]").addEventListener("click", function () {
    view.yaw = YAW;
    view.pitch = PITCH;
    controls.redraw();
  });
})();

// The report's replay of 3-D games: plain JavaScript, no libraries. The games are the JSON in
// <script id="replay3d-data">: [{title, width, height, depth, obstacles: [[x, y, z, w, h, d]],
// agents: [id], positions: [[[x, y, z] per agent] per step], labels: [[label per pursuer...,
// cooperative per pair of pursuers] per step], outcome, and with more than one pair, pairs].
// The view is a perspective one as in the report's pictures (pursuit_plot::render3d): z up, a
// shaded floor, each path's shadow on it and a drop line from each agent to it, discs sized by
// their distance from the eye. Dragging on the view turns it (left-right around the vertical
// axis, up-down to look from higher or lower); "reset view" turns it back. The step controls
// are the 2-D replay's. Opened as report.html#selftest the page drives every control itself
// (the game list, first, back, forward, last, the slider, the arrow keys, a drag, reset view,
// play and pause), checks after each the step shown and that every agent's disc is drawn where
// the data and the view put it, and writes the result into the body attribute
// data-selftest3d, and every script error into data-errors.
(function () {
  "use strict";
  var root = document.getElementById("replay3d");
  if (!root) {
    return;
  }
  window.addEventListener("error", function (e) {
    var before = document.body.getAttribute("data-errors");
    document.body.setAttribute("data-errors", (before ? before + " | " : "") + String(e.message));
  });
  var games = JSON.parse(document.getElementById("replay3d-data").textContent);
  var canvas = root.querySelector("canvas");
  var ctx = canvas.getContext("2d");
  var select = root.querySelector("select");
  var slider = root.querySelector("input[type=range]");
  var info = root.querySelector(".info");
  var playButton = root.querySelector("[data-do=play]");
  var colours = ["#d62728", "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"];
  var evaderColour = "#2ca02c";
  // The view of the pictures: turned -0.55 rad around z, looking down 0.5 rad, the eye 2.4
  // view diagonals from the centre.
  var YAW = -0.55;
  var PITCH = 0.5;
  var view = { yaw: YAW, pitch: PITCH };
  var g = 0;
  var t = 0;
  var timer = null;

  games.forEach(function (game, i) {
    var o = document.createElement("option");
    o.value = String(i);
    o.textContent = game.title;
    select.appendChild(o);
  });

  function colourOf(game, a) {
    return a === game.agents.length - 1 ? evaderColour : colours[a % colours.length];
  }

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

  function draw() {
    var game = games[g];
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
      ctx.strokeStyle = colourOf(game, a);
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
      ctx.fillStyle = colourOf(game, a);
      ctx.beginPath();
      ctx.arc(d.x, d.y, d.r, 0, 2 * Math.PI);
      ctx.fill();
      ctx.font = "bold 13px sans-serif";
      ctx.textAlign = "left";
      ctx.textBaseline = "bottom";
      ctx.fillText(a === n - 1 ? "E" : "P" + (a + 1), d.x + d.r * 0.8, d.y - d.r * 0.8);
    });
    var steps = game.positions.length - 1;
    var lines = ["step " + t + " of " + steps, ""];
    if (t > 0 && game.labels.length >= t) {
      var l = game.labels[t - 1];
      for (var m = 0; m < l.length; m++) {
        var who = m < n - 1 ? game.agents[m] : game.pairs ? "cooperative, " + game.pairs[m - (n - 1)] : "cooperative";
        lines.push(who + ": " + l[m]);
      }
    }
    if (t === steps) {
      lines.push("", game.outcome);
    }
    info.textContent = lines.join("\n");
    slider.max = String(steps);
    slider.value = String(t);
  }

  function stop() {
    if (timer !== null) {
      clearInterval(timer);
      timer = null;
    }
    playButton.textContent = "\u25B6";
  }

  function go(step) {
    var steps = games[g].positions.length - 1;
    t = Math.max(0, Math.min(steps, step));
    draw();
  }

  function play() {
    if (timer !== null) {
      stop();
      return;
    }
    if (t >= games[g].positions.length - 1) {
      t = 0;
    }
    playButton.textContent = "\u23F8";
    timer = setInterval(function () {
      if (t >= games[g].positions.length - 1) {
        stop();
      } else {
        go(t + 1);
      }
    }, 350);
  }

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
    draw();
  });
  window.addEventListener("pointerup", function () { drag = null; });

  root.querySelector("[data-do=first]").addEventListener("click", function () { stop(); go(0); });
  root.querySelector("[data-do=back]").addEventListener("click", function () { stop(); go(t - 1); });
  root.querySelector("[data-do=forward]").addEventListener("click", function () { stop(); go(t + 1); });
  root.querySelector("[data-do=last]").addEventListener("click", function () { stop(); go(games[g].positions.length); });
  root.querySelector("[data-do=reset]").addEventListener("click", function () {
    view.yaw = YAW;
    view.pitch = PITCH;
    draw();
  });
  playButton.addEventListener("click", play);
  slider.addEventListener("input", function () { stop(); go(Number(slider.value)); });
  select.addEventListener("change", function () { stop(); g = Number(select.value); go(0); });
  // The arrow keys step the replay the pointer or the focus was last in (the 2-D one, in
  // replay.js, by default).
  function mine() { window.pursuitReplayKeys = "3d"; }
  root.addEventListener("pointerenter", mine);
  root.addEventListener("focusin", mine);
  document.addEventListener("keydown", function (e) {
    if (window.pursuitReplayKeys !== "3d" && document.getElementById("replay")) {
      return;
    }
    if (e.key === "ArrowRight") { stop(); go(t + 1); }
    if (e.key === "ArrowLeft") { stop(); go(t - 1); }
  });
  go(0);

  if (window.location.hash === "#selftest") {
    selftest();
  }

  function selftest() {
    var problems = [];
    var discs = 0;
    var frames = 0;
    function rgb(hex) {
      return [1, 3, 5].map(function (i) { return parseInt(hex.substr(i, 2), 16); });
    }
    // The step the page shows, in its text, its slider and its state, is `step`, and each agent
    // whose disc no nearer disc overlaps is a disc of its colour where the view puts it.
    function expect(what, step) {
      frames += 1;
      var head = info.textContent.split("\n")[0];
      if (head.indexOf("step " + step + " of ") !== 0 || t !== step || Number(slider.value) !== step) {
        problems.push(games[g].title + ", " + what + ": shows '" + head + "', expected step " + step);
        return;
      }
      var game = games[g];
      var cam = camera(game);
      var n = game.agents.length;
      for (var a = 0; a < n; a++) {
        var d = disc(game, cam, step, a);
        var hidden = false;
        for (var b = 0; b < n; b++) {
          var o = disc(game, cam, step, b);
          var nearer = o.depth < d.depth || (o.depth === d.depth && b > a);
          hidden = hidden || (b !== a && nearer && Math.hypot(o.x - d.x, o.y - d.y) < o.r + d.r * 0.5 + 14);
        }
        if (hidden) {
          continue;
        }
        // A point inside the disc, below its centre (the name is up and right of it).
        var pixel = ctx.getImageData(Math.round(d.x), Math.round(d.y + d.r * 0.4), 1, 1).data;
        var want = rgb(colourOf(game, a));
        var off = Math.max(Math.abs(pixel[0] - want[0]), Math.abs(pixel[1] - want[1]), Math.abs(pixel[2] - want[2]));
        if (off > 8) {
          problems.push(game.title + ", " + what + ": agent " + a + " is not drawn at (" + game.positions[step][a] + ") at step " + step);
        }
        discs += 1;
      }
    }
    function click(name) {
      root.querySelector("[data-do=" + name + "]").click();
    }
    function key(name) {
      document.dispatchEvent(new KeyboardEvent("keydown", { key: name }));
    }
    function pointer(type, x, y, target) {
      var r = canvas.getBoundingClientRect();
      target.dispatchEvent(new PointerEvent(type, { clientX: r.left + x, clientY: r.top + y, bubbles: true, pointerId: 1 }));
    }
    root.dispatchEvent(new PointerEvent("pointerenter"));
    for (var i = 0; i < games.length; i++) {
      select.value = String(i);
      select.dispatchEvent(new Event("change"));
      var steps = games[i].positions.length - 1;
      var at = 0;
      var move = function (s) { at = Math.max(0, Math.min(steps, s)); return at; };
      expect("choosing the game", 0);
      var first = canvas.toDataURL();
      click("back");
      expect("back at the first step", move(at - 1));
      click("forward");
      click("forward");
      expect("forward twice", move(at + 2));
      var second = canvas.toDataURL();
      if (steps >= 2 && second === first) {
        problems.push(games[i].title + ": stepping forward did not change the frame");
      }
      // A drag turns the view by what it says, keeps the step, and reset view turns it back.
      pointer("pointerdown", 200, 200, canvas);
      pointer("pointermove", 260, 220, window);
      pointer("pointerup", 260, 220, window);
      if (Math.abs(view.yaw - (YAW + 0.6)) > 1e-9 || Math.abs(view.pitch - (PITCH + 0.2)) > 1e-9) {
        problems.push(games[i].title + ": a drag of (60, 20) pixels turned the view to " + view.yaw + ", " + view.pitch);
      }
      if (canvas.toDataURL() === second) {
        problems.push(games[i].title + ": turning the view did not change the frame");
      }
      expect("after turning the view", at);
      click("reset");
      if (canvas.toDataURL() !== second) {
        problems.push(games[i].title + ": reset view did not restore the frame");
      }
      click("back");
      expect("back", move(at - 1));
      click("last");
      expect("last", move(steps));
      if (info.textContent.indexOf(games[i].outcome) < 0) {
        problems.push(games[i].title + ": the last step does not show the outcome");
      }
      click("forward");
      expect("forward at the last step", move(at + 1));
      click("first");
      expect("first", move(0));
      if (canvas.toDataURL() !== first) {
        problems.push(games[i].title + ": first did not restore the first frame");
      }
      slider.value = String(Math.min(steps, 2));
      slider.dispatchEvent(new Event("input"));
      expect("the slider", move(2));
      if (canvas.toDataURL() !== second) {
        problems.push(games[i].title + ": the slider's frame is not the one stepping gives");
      }
      key("ArrowRight");
      expect("the right arrow", move(at + 1));
      key("ArrowLeft");
      key("ArrowLeft");
      expect("the left arrow", move(at - 2));
    }
    var longest = 0;
    games.forEach(function (game, i) {
      if (game.positions.length > games[longest].positions.length) {
        longest = i;
      }
    });
    select.value = String(longest);
    select.dispatchEvent(new Event("change"));
    if (games[longest].positions.length < 3) {
      problems.push("no game of two steps or more to play and pause");
    }
    click("play");
    setTimeout(function () {
      if (t !== 1 || timer === null) {
        problems.push("play did not step once in 400 ms (step " + t + ")");
      }
      expect("playing", t);
      click("play");
      var paused = t;
      setTimeout(function () {
        if (t !== paused || timer !== null) {
          problems.push("pause did not hold the replay (step " + paused + ", then " + t + ")");
        }
        expect("paused", paused);
        var result = problems.length === 0 ? "ok" : problems.join(" | ");
        document.body.setAttribute(
          "data-selftest3d",
          result + " (" + games.length + " games, " + frames + " frames, " + discs + " discs checked)"
        );
      }, 1000);
    }, 400);
  }
})();

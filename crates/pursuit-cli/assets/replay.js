// The report's replay of 2-D games: plain JavaScript, no libraries. The games are the JSON in
// <script id="replay-data">: [{title, width, height, obstacles: [[x, y, w, h]], agents: [id],
// positions: [[[x, y] per agent] per step], labels: [[label per pursuer..., cooperative per
// pair of pursuers] per step], outcome, and with more than one pair, pairs: [name per pair]}].
// This file draws the grid and the agents; the controls and the self-test (opened as
// report.html#selftest: every control, each frame's step and every agent's disc, into the body
// attribute data-selftest-2d) are replay-controls.js's.
(function () {
  "use strict";
  var root = document.getElementById("replay");
  if (!root) {
    return;
  }
  var games = JSON.parse(document.getElementById("replay-data").textContent);
  var canvas = root.querySelector("canvas");
  var ctx = canvas.getContext("2d");
  // Where the last frame put the grid: its lowest column, highest row and cell size in pixels.
  var layout = null;

  function bounds(game) {
    var b = { x0: 0, y0: 0, x1: game.width - 1, y1: game.height - 1 };
    game.positions.forEach(function (step) {
      step.forEach(function (p) {
        b.x0 = Math.min(b.x0, p[0]);
        b.y0 = Math.min(b.y0, p[1]);
        b.x1 = Math.max(b.x1, p[0]);
        b.y1 = Math.max(b.y1, p[1]);
      });
    });
    return b;
  }

  function draw(game, t) {
    var b = bounds(game);
    var cols = b.x1 - b.x0 + 1;
    var rows = b.y1 - b.y0 + 1;
    var cell = Math.floor(Math.min(560 / cols, 560 / rows));
    canvas.width = cols * cell + 2;
    canvas.height = rows * cell + 2;
    // Cell (x, y) with y up: its top-left corner on the canvas.
    var px = function (x) { return 1 + (x - b.x0) * cell; };
    var py = function (y) { return 1 + (b.y1 - y) * cell; };
    layout = { x0: b.x0, y1: b.y1, cell: cell };
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.fillStyle = "#f4f4f4";
    ctx.fillRect(px(0), py(game.height - 1), game.width * cell, game.height * cell);
    ctx.strokeStyle = "#dddddd";
    ctx.lineWidth = 1;
    for (var x = b.x0; x <= b.x1 + 1; x++) {
      ctx.beginPath();
      ctx.moveTo(px(x), 1);
      ctx.lineTo(px(x), canvas.height - 1);
      ctx.stroke();
    }
    for (var y = b.y0 - 1; y <= b.y1; y++) {
      ctx.beginPath();
      ctx.moveTo(1, py(y));
      ctx.lineTo(canvas.width - 1, py(y));
      ctx.stroke();
    }
    ctx.strokeStyle = "#333333";
    ctx.lineWidth = 2;
    ctx.strokeRect(px(0), py(game.height - 1), game.width * cell, game.height * cell);
    ctx.fillStyle = "#666666";
    game.obstacles.forEach(function (o) {
      ctx.fillRect(px(o[0]), py(o[1] + o[3] - 1), o[2] * cell, o[3] * cell);
    });
    var n = game.agents.length;
    for (var a = 0; a < n; a++) {
      var colour = pursuitReplay.colour(game, a);
      ctx.strokeStyle = colour;
      ctx.lineWidth = 3;
      ctx.globalAlpha = 0.5;
      ctx.beginPath();
      for (var s = 0; s <= t; s++) {
        var p = game.positions[s][a];
        var cx = px(p[0]) + cell / 2;
        var cy = py(p[1]) + cell / 2;
        if (s === 0) {
          ctx.moveTo(cx, cy);
        } else {
          ctx.lineTo(cx, cy);
        }
      }
      ctx.stroke();
      ctx.globalAlpha = 1;
      var q = game.positions[t][a];
      ctx.fillStyle = colour;
      ctx.beginPath();
      ctx.arc(px(q[0]) + cell / 2, py(q[1]) + cell / 2, cell * 0.36, 0, 2 * Math.PI);
      ctx.fill();
      ctx.fillStyle = "#ffffff";
      ctx.font = "bold " + Math.floor(cell * 0.4) + "px sans-serif";
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText(a === n - 1 ? "E" : "P" + (a + 1), px(q[0]) + cell / 2, py(q[1]) + cell / 2);
    }
  }

  // A point inside each agent's disc not hidden under a later one, clear of its label and of
  // the trails through the centre.
  function samples(game, t) {
    var at = game.positions[t];
    var out = [];
    for (var a = 0; a < at.length; a++) {
      var hidden = false;
      for (var b = a + 1; b < at.length; b++) {
        hidden = hidden || (at[b][0] === at[a][0] && at[b][1] === at[a][1]);
      }
      if (!hidden) {
        out.push({
          agent: a,
          x: 1 + (at[a][0] - layout.x0 + 0.5 + 0.22) * layout.cell,
          y: 1 + (layout.y1 - at[a][1] + 0.5 - 0.24) * layout.cell,
          colour: pursuitReplay.colour(game, a),
        });
      }
    }
    return out;
  }

  pursuitReplay(root, games, { draw: draw, samples: samples }, "2d");
})();

// The report's interactive replay: plain JavaScript, no libraries. The games are the JSON in
// <script id="replay-data">: [{title, width, height, obstacles: [[x, y, w, h]], agents: [id],
// positions: [[[x, y] per agent] per step], labels: [[label per pursuer..., cooperative] per
// step], outcome}]. Opened as report.html#selftest the page steps the replay itself and writes
// the result into the body attribute data-selftest, and every script error into data-errors (the
// browser test reads both).
(function () {
  "use strict";
  var errors = [];
  window.addEventListener("error", function (e) {
    errors.push(String(e.message));
    document.body.setAttribute("data-errors", errors.join(" | "));
  });
  var root = document.getElementById("replay");
  if (!root) {
    return;
  }
  var games = JSON.parse(document.getElementById("replay-data").textContent);
  var canvas = root.querySelector("canvas");
  var ctx = canvas.getContext("2d");
  var select = root.querySelector("select");
  var slider = root.querySelector("input[type=range]");
  var info = root.querySelector(".info");
  var playButton = root.querySelector("[data-do=play]");
  // The colours of the figures (pursuit_analysis::render).
  var colours = ["#d62728", "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"];
  var evaderColour = "#2ca02c";
  var g = 0;
  var t = 0;
  var timer = null;

  games.forEach(function (game, i) {
    var o = document.createElement("option");
    o.value = String(i);
    o.textContent = game.title;
    select.appendChild(o);
  });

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

  function draw() {
    var game = games[g];
    var b = bounds(game);
    var cols = b.x1 - b.x0 + 1;
    var rows = b.y1 - b.y0 + 1;
    var cell = Math.floor(Math.min(560 / cols, 560 / rows));
    canvas.width = cols * cell + 2;
    canvas.height = rows * cell + 2;
    // Cell (x, y) with y up: its top-left corner on the canvas.
    var px = function (x) { return 1 + (x - b.x0) * cell; };
    var py = function (y) { return 1 + (b.y1 - y) * cell; };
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
      var colour = a === n - 1 ? evaderColour : colours[a % colours.length];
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
    var steps = game.positions.length - 1;
    var lines = ["step " + t + " of " + steps, ""];
    if (t > 0 && game.labels.length >= t) {
      var l = game.labels[t - 1];
      for (var k = 0; k < l.length; k++) {
        var who = k < n - 1 ? game.agents[k] : "cooperative";
        lines.push(who + ": " + l[k]);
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

  root.querySelector("[data-do=first]").addEventListener("click", function () { stop(); go(0); });
  root.querySelector("[data-do=back]").addEventListener("click", function () { stop(); go(t - 1); });
  root.querySelector("[data-do=forward]").addEventListener("click", function () { stop(); go(t + 1); });
  root.querySelector("[data-do=last]").addEventListener("click", function () { stop(); go(games[g].positions.length); });
  playButton.addEventListener("click", play);
  slider.addEventListener("input", function () { stop(); go(Number(slider.value)); });
  select.addEventListener("change", function () { stop(); g = Number(select.value); go(0); });
  document.addEventListener("keydown", function (e) {
    if (e.key === "ArrowRight") { stop(); go(t + 1); }
    if (e.key === "ArrowLeft") { stop(); go(t - 1); }
  });
  go(0);

  if (window.location.hash === "#selftest") {
    var result = "ok";
    var before = canvas.toDataURL();
    root.querySelector("[data-do=forward]").click();
    root.querySelector("[data-do=forward]").click();
    var after = canvas.toDataURL();
    root.querySelector("[data-do=back]").click();
    root.querySelector("[data-do=back]").click();
    var back = canvas.toDataURL();
    if (before === after) {
      result = "stepping forward did not change the frame";
    } else if (before !== back) {
      result = "stepping back did not restore the first frame";
    }
    if (games.length > 1) {
      select.value = "1";
      select.dispatchEvent(new Event("change"));
      if (info.textContent.indexOf("step 0 of") !== 0) {
        result = "choosing another game did not restart the replay";
      }
    }
    document.body.setAttribute("data-selftest", result + " (" + games.length + " games)");
  }
})();

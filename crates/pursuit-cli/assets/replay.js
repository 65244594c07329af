// The report's interactive replay: plain JavaScript, no libraries. The games are the JSON in
// <script id="replay-data">: [{title, width, height, obstacles: [[x, y, w, h]], agents: [id],
// positions: [[[x, y] per agent] per step], labels: [[label per pursuer..., cooperative per
// pair of pursuers] per step], outcome, and with more than one pair, pairs: [name per pair]}]. Opened as report.html#selftest the page drives every control itself (the
// game list, first, back, forward, last, the slider, the arrow keys, play and pause), checks
// after each the step shown and that every agent's disc is drawn where the data puts it, and
// writes the result into the body attribute data-selftest, and every script error into
// data-errors (the browser test reads both).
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
  // Where the last frame put the grid: its lowest column, highest row and cell size in pixels.
  var layout = null;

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
        var who = k < n - 1 ? game.agents[k] : game.pairs ? "cooperative, " + game.pairs[k - (n - 1)] : "cooperative";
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
  // The arrow keys step this replay unless the pointer or the focus was last in the 3-D one
  // (replay3d.js), which sets window.pursuitReplayKeys to "3d".
  function mine() { window.pursuitReplayKeys = "2d"; }
  root.addEventListener("pointerenter", mine);
  root.addEventListener("focusin", mine);
  document.addEventListener("keydown", function (e) {
    if (window.pursuitReplayKeys === "3d") {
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
    // not hidden under a later one is a disc of its colour on its cell.
    function expect(what, step) {
      frames += 1;
      var head = info.textContent.split("\n")[0];
      if (head.indexOf("step " + step + " of ") !== 0 || t !== step || Number(slider.value) !== step) {
        problems.push(games[g].title + ", " + what + ": shows '" + head + "', expected step " + step);
        return;
      }
      var at = games[g].positions[step];
      var cell = layout.cell;
      for (var a = 0; a < at.length; a++) {
        var hidden = false;
        for (var b = a + 1; b < at.length; b++) {
          hidden = hidden || (at[b][0] === at[a][0] && at[b][1] === at[a][1]);
        }
        if (hidden) {
          continue;
        }
        // A point inside the disc, clear of its label and of the trails through the centre.
        var x = Math.round(1 + (at[a][0] - layout.x0 + 0.5 + 0.22) * cell);
        var y = Math.round(1 + (layout.y1 - at[a][1] + 0.5 - 0.24) * cell);
        var pixel = ctx.getImageData(x, y, 1, 1).data;
        var want = rgb(a === at.length - 1 ? evaderColour : colours[a % colours.length]);
        var off = Math.max(Math.abs(pixel[0] - want[0]), Math.abs(pixel[1] - want[1]), Math.abs(pixel[2] - want[2]));
        if (off > 8) {
          problems.push(games[g].title + ", " + what + ": agent " + a + " is not drawn on (" + at[a] + ") at step " + step);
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
    // Play runs the longest game on from its start (a step every 350 ms), and pause holds it.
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
          "data-selftest",
          result + " (" + games.length + " games, " + frames + " frames, " + discs + " discs checked)"
        );
      }, 1000);
    }, 400);
  }
})();

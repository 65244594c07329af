// What every replay of the report shares (assets/replay.js draws 2-D games, replay3d.js 3-D
// ones): the game list, first, back, play and pause, forward, last, the slider, the arrow keys,
// each step's labels, and the self-test that drives them all. Plain JavaScript, no libraries.
//
// pursuitReplay(root, games, view, name) runs the replay in element `root` of `games` (the JSON
// the report writes beside it: title, positions per step per agent, labels per move, outcome,
// agents, and with more than one pair of pursuers, pairs). The view draws: view.draw(game, t)
// draws step t on the canvas, view.samples(game, t) names a pixel inside each agent's disc that
// no other disc covers ([{agent, x, y, colour}]), and view.selftest(check), if given, adds its
// own checks to the self-test after its first steps; pursuitReplay.colour(game, a) is agent
// a's colour. The arrow keys step the replay the pointer
// or the focus was last in (the first replay of the page until then). Opened as
// report.html#selftest each replay drives every control itself, checks after each the step
// shown and every agent's disc, and writes the result into the body attribute
// data-selftest-NAME; every script error goes into data-errors (the browser test reads both).
var pursuitReplay = (function () {
  "use strict";
  var errors = [];
  window.addEventListener("error", function (e) {
    errors.push(String(e.message));
    document.body.setAttribute("data-errors", errors.join(" | "));
  });
  // The replay the arrow keys step until the pointer or the focus enters another.
  var firstReplay = null;
  var keysTo = null;
  // The colours of the figures (pursuit_plot::colours): pursuers in order, the evader green.
  var colours = ["#d62728", "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"];
  var evaderColour = "#2ca02c";

  var replay = function (root, games, view, name) {
    var canvas = root.querySelector("canvas");
    var ctx = canvas.getContext("2d");
    var select = root.querySelector("select");
    var slider = root.querySelector("input[type=range]");
    var info = root.querySelector(".info");
    var playButton = root.querySelector("[data-do=play]");
    var g = 0;
    var t = 0;
    var timer = null;

    games.forEach(function (game, i) {
      var o = document.createElement("option");
      o.value = String(i);
      o.textContent = game.title;
      select.appendChild(o);
    });

    function draw() {
      var game = games[g];
      view.draw(game, t);
      var n = game.agents.length;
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
    if (firstReplay === null) {
      firstReplay = name;
    }
    function mine() { keysTo = name; }
    root.addEventListener("pointerenter", mine);
    root.addEventListener("focusin", mine);
    document.addEventListener("keydown", function (e) {
      if ((keysTo || firstReplay) !== name) {
        return;
      }
      if (e.key === "ArrowRight") { stop(); go(t + 1); }
      if (e.key === "ArrowLeft") { stop(); go(t - 1); }
    });
    go(0);

    // After the caller has set up its own listeners (a 3-D view's drag).
    if (window.location.hash === "#selftest") {
      setTimeout(selftest, 0);
    }

    function selftest() {
      var problems = [];
      var discs = 0;
      var frames = 0;
      function rgb(hex) {
        return [1, 3, 5].map(function (i) { return parseInt(hex.substr(i, 2), 16); });
      }
      // The step the page shows, in its text, its slider and its state, is `step`, and each
      // agent the view can see is a disc of its colour where the view puts it.
      function expect(what, step) {
        frames += 1;
        var head = info.textContent.split("\n")[0];
        if (head.indexOf("step " + step + " of ") !== 0 || t !== step || Number(slider.value) !== step) {
          problems.push(games[g].title + ", " + what + ": shows '" + head + "', expected step " + step);
          return;
        }
        view.samples(games[g], step).forEach(function (s) {
          var pixel = ctx.getImageData(Math.round(s.x), Math.round(s.y), 1, 1).data;
          var want = rgb(s.colour);
          var off = Math.max(Math.abs(pixel[0] - want[0]), Math.abs(pixel[1] - want[1]), Math.abs(pixel[2] - want[2]));
          if (off > 8) {
            problems.push(games[g].title + ", " + what + ": agent " + s.agent + " is not drawn on (" + games[g].positions[step][s.agent] + ") at step " + step);
          }
          discs += 1;
        });
      }
      function click(button) {
        root.querySelector("[data-do=" + button + "]").click();
      }
      function key(k) {
        document.dispatchEvent(new KeyboardEvent("keydown", { key: k }));
      }
      // The arrow keys are this replay's while it tests itself.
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
        if (view.selftest) {
          view.selftest({ problems: problems, expect: expect, step: at, frame: second, title: games[i].title });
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
      games.forEach(function (game, j) {
        if (game.positions.length > games[longest].positions.length) {
          longest = j;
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
            "data-selftest-" + name,
            result + " (" + games.length + " games, " + frames + " frames, " + discs + " discs checked)"
          );
        }, 1000);
      }, 400);
    }

    return { redraw: draw };
  };
  // The colour of agent `a` of `game` (the evader is the last agent), for the views.
  replay.colour = function (game, a) {
    return a === game.agents.length - 1 ? evaderColour : colours[a % colours.length];
  };
  return replay;
})();

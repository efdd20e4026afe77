// The report's episode players: every <figure class="player"> holds its data as JSON
// ({scale, field, goal: [x, y, r], lanes: [{label, cell, outcome, steps, dog, sheep,
// clusters, option}]}, positions as integers of 1/scale field units; a lane's `clusters`
// entry is 0 where the labels did not change, its `option` entry 0 where no option ran,
// else [collect?, P_a x, P_a y, P_b x, P_b y]). The lanes play in sync on one step clock;
// a lane shows its last frame at or before the clock and holds its end once it is over.
// Each player's state is window.shepherdPlayers[id]: `step`, `playing`, `last`, `seek(s)`,
// `play()`, `pause()`, and `drawn[k]` = what lane k shows now, in field units.
(function () {
  "use strict";
  var PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
    "#bcbd22", "#17becf"];
  var DOG = "#d62728", COLLECT = "#ff9900", DRIVE = "#3380ff", GOAL = "rgba(0,158,115,0.3)";
  var TRAIL = 60, SIZE = 300;
  window.shepherdPlayers = window.shepherdPlayers || {};

  // The index of the last frame whose step is at most `step` (0 before the first).
  function frameIndex(steps, step) {
    var lo = 0, hi = steps.length - 1;
    if (step <= steps[0]) return 0;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (steps[mid] <= step) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function setUp(fig) {
    var data = JSON.parse(fig.querySelector("script.data").textContent);
    var s = data.scale, field = data.field;
    data.lanes.forEach(function (lane) {
      var current = [];
      lane.clusters = lane.clusters.map(function (c) {
        if (c !== 0) current = c;
        return current;
      });
    });
    var holder = fig.querySelector(".lanes");
    var canvases = data.lanes.map(function (lane) {
      var div = document.createElement("div");
      div.className = "lane";
      var canvas = document.createElement("canvas");
      canvas.width = SIZE;
      canvas.height = SIZE;
      var caption = document.createElement("div");
      caption.textContent = lane.label + ": " + lane.outcome;
      div.appendChild(canvas);
      div.appendChild(caption);
      holder.appendChild(div);
      return canvas;
    });
    var slider = fig.querySelector("input.step");
    var button = fig.querySelector("button.play");
    var speed = fig.querySelector("select.speed");
    var now = fig.querySelector(".now");
    var last = Math.max.apply(null, data.lanes.map(function (l) {
      return l.steps[l.steps.length - 1];
    }));
    slider.max = String(last);
    var state = { step: 0, playing: false, last: last, drawn: [] };

    function lanePositions(lane, step) {
      var i = frameIndex(lane.steps, step);
      var sheep = lane.sheep[i], pts = [];
      for (var j = 0; j < sheep.length; j += 2) pts.push([sheep[j] / s, sheep[j + 1] / s]);
      var o = lane.option[i];
      return {
        frame: i,
        frameStep: lane.steps[i],
        dog: [lane.dog[2 * i] / s, lane.dog[2 * i + 1] / s],
        sheep: pts,
        clusters: lane.clusters[i],
        option: o === 0 ? null : {
          mode: o[0] ? "collect" : "drive",
          pA: [o[1] / s, o[2] / s],
          pB: [o[3] / s, o[4] / s]
        }
      };
    }

    function drawLane(k) {
      var lane = data.lanes[k], canvas = canvases[k], ctx = canvas.getContext("2d");
      var p = lanePositions(lane, state.step);
      var m = SIZE / field;
      var X = function (x) { return x * m; };
      var Y = function (y) { return (field - y) * m; };
      ctx.clearRect(0, 0, SIZE, SIZE);
      ctx.fillStyle = "#fafafa";
      ctx.fillRect(0, 0, SIZE, SIZE);
      ctx.fillStyle = GOAL;
      ctx.beginPath();
      ctx.arc(X(data.goal[0]), Y(data.goal[1]), data.goal[2] * m, 0, 2 * Math.PI);
      ctx.fill();
      ctx.strokeStyle = "rgba(214,39,40,0.35)";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      for (var t = Math.max(0, p.frame - TRAIL); t <= p.frame; t++) {
        var dx = X(lane.dog[2 * t] / s), dy = Y(lane.dog[2 * t + 1] / s);
        if (t === Math.max(0, p.frame - TRAIL)) ctx.moveTo(dx, dy); else ctx.lineTo(dx, dy);
      }
      ctx.stroke();
      p.sheep.forEach(function (q, j) {
        ctx.fillStyle = PALETTE[(p.clusters[j] || 0) % PALETTE.length];
        ctx.beginPath();
        ctx.arc(X(q[0]), Y(q[1]), 2.5, 0, 2 * Math.PI);
        ctx.fill();
      });
      if (p.option) {
        ctx.strokeStyle = p.option.mode === "collect" ? COLLECT : DRIVE;
        ctx.lineWidth = 2;
        ctx.beginPath();
        ctx.moveTo(X(p.option.pA[0]), Y(p.option.pA[1]));
        ctx.lineTo(X(p.option.pB[0]), Y(p.option.pB[1]));
        ctx.stroke();
        ctx.fillStyle = ctx.strokeStyle;
        ctx.font = "12px sans-serif";
        ctx.fillText(p.option.mode, 6, 16);
      }
      ctx.fillStyle = "#444";
      ctx.font = "12px sans-serif";
      var end = lane.steps[lane.steps.length - 1];
      ctx.fillText(state.step >= end ? "ended at step " + end : "step " + p.frameStep,
        6, SIZE - 6);
      // The dog last, over everything.
      ctx.fillStyle = DOG;
      ctx.beginPath();
      ctx.arc(X(p.dog[0]), Y(p.dog[1]), 4.5, 0, 2 * Math.PI);
      ctx.fill();
      state.drawn[k] = p;
    }

    function draw() {
      for (var k = 0; k < data.lanes.length; k++) drawLane(k);
      slider.value = String(Math.round(state.step));
      now.textContent = "step " + Math.round(state.step) + " of " + last;
    }

    var previous = null;
    function tick(time) {
      if (!state.playing) return;
      if (previous !== null) {
        state.step = Math.min(last, state.step + Number(speed.value) * (time - previous) / 1000);
      }
      previous = time;
      draw();
      if (state.step >= last) state.pause(); else requestAnimationFrame(tick);
    }
    state.play = function () {
      if (state.step >= last) state.step = 0;
      state.playing = true;
      previous = null;
      button.textContent = "Pause";
      requestAnimationFrame(tick);
    };
    state.pause = function () {
      state.playing = false;
      button.textContent = "Play";
    };
    state.seek = function (step) {
      state.step = Math.max(0, Math.min(last, step));
      draw();
    };
    state.positionsAt = function (k, step) { return lanePositions(data.lanes[k], step); };
    button.addEventListener("click", function () {
      if (state.playing) state.pause(); else state.play();
    });
    slider.addEventListener("input", function () { state.seek(Number(slider.value)); });
    draw();
    window.shepherdPlayers[fig.id] = state;
  }

  document.querySelectorAll("figure.player").forEach(setUp);
})();

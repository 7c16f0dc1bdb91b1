/* Keyboard help of the vdlab app.
 * - A focused field of a parameter row is described by its row's help text (aria-describedby), which the
 *   stylesheet shows while the row has focus.
 * - F1, or ? outside a text field, opens and closes the help panel of the screen on view and moves the focus
 *   to it. */
(function () {
  "use strict";
  function isField(el) {
    return el && (el.tagName === "INPUT" || el.tagName === "TEXTAREA" || el.tagName === "SELECT" ||
                  el.isContentEditable);
  }
  document.addEventListener("focusin", function (event) {
    var el = event.target;
    if (!isField(el) || !el.closest) { return; }
    var row = el.closest(".param-row, .field-with-help");
    var wrap = row && row.querySelector(".help-wrap[data-help]");
    if (wrap) {
      var id = wrap.getAttribute("data-help");
      var have = (el.getAttribute("aria-describedby") || "").split(/\s+/);
      if (have.indexOf(id) < 0) { el.setAttribute("aria-describedby", (have.join(" ") + " " + id).trim()); }
    }
  });
  document.addEventListener("keydown", function (event) {
    var helpKey = event.key === "F1" || (event.key === "?" && !isField(event.target));
    if (!helpKey || event.ctrlKey || event.altKey || event.metaKey) { return; }
    var panels = document.querySelectorAll("details.screen-help");
    for (var i = 0; i < panels.length; i++) {
      var panel = panels[i];
      if (panel.offsetParent === null) { continue; }  /* a screen not on view */
      event.preventDefault();
      panel.open = !panel.open;
      var summary = panel.querySelector("summary");
      if (summary) { summary.focus(); }
      return;
    }
  });
})();

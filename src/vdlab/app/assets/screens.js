/* Keyboard help of the vdlab app (beside the page frame's own wiring).
 * - A focused field of a form row shows its row's help and is described by it (aria-describedby): the row's own
 *   help text (.help-tip of a help button) or, in rows whose "?" carries its text as an attribute (data-help or
 *   title), that text in a tip this script shows under the row while the field has focus.
 * - A "?" that is not yet a tab stop becomes one.
 * - F1, or ? outside a text field, opens and closes the help panel of the screen on view and moves the focus
 *   to it. */
(function () {
  "use strict";
  var TIP_ID = "field-help-tip";

  function isField(el) {
    return el && (el.tagName === "INPUT" || el.tagName === "TEXTAREA" || el.tagName === "SELECT" ||
                  el.isContentEditable);
  }

  function describe(el, id) {
    var have = (el.getAttribute("aria-describedby") || "").split(/\s+/).filter(Boolean);
    if (have.indexOf(id) < 0) { have.push(id); el.setAttribute("aria-describedby", have.join(" ")); }
  }

  function sharedTip() {
    var tip = document.getElementById(TIP_ID);
    if (!tip) {
      tip = document.createElement("div");
      tip.id = TIP_ID;
      tip.setAttribute("role", "tooltip");
      tip.className = "field-help-tip";
      tip.hidden = true;
      document.body.appendChild(tip);
    }
    return tip;
  }

  document.addEventListener("focusin", function (event) {
    var el = event.target;
    if (!isField(el) || !el.closest) { return; }
    var row = el.closest(".param-row, .field-with-help");
    if (!row) { return; }
    var own = row.querySelector(".help-wrap[data-help-tip]");
    if (own) { describe(el, own.getAttribute("data-help-tip")); return; }  /* shown by the stylesheet */
    var icon = row.querySelector(".help-icon");
    var text = icon && (icon.getAttribute("data-help") || icon.getAttribute("title"));
    if (!text) { return; }
    var tip = sharedTip();
    tip.textContent = text;
    var box = row.getBoundingClientRect();
    tip.style.left = Math.max(4, box.left + window.scrollX) + "px";
    tip.style.top = (box.bottom + window.scrollY + 2) + "px";
    tip.hidden = false;
    describe(el, TIP_ID);
  });

  document.addEventListener("focusout", function () {
    var tip = document.getElementById(TIP_ID);
    if (tip) { tip.hidden = true; }
  });

  function focusableIcons() {
    var icons = document.querySelectorAll(".help-icon:not([tabindex])");
    for (var i = 0; i < icons.length; i++) {
      icons[i].setAttribute("tabindex", "0");
      if (!icons[i].getAttribute("aria-label") && icons[i].getAttribute("title")) {
        icons[i].setAttribute("aria-label", "help: " + icons[i].getAttribute("title"));
      }
    }
  }
  new MutationObserver(focusableIcons).observe(document.documentElement, {childList: true, subtree: true});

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

/* vdlab web app: keyboard and screen-reader wiring of the page frame and of Dash's components.

   Dash serves this file from vdlab/app/assets with the page. It does not change what the screens show; it adds
   what the components leave out:
   - the screen tabs (dcc.Tabs renders plain divs) become an ARIA tablist: one tab stop, the arrow keys, Home and
     End move between the screens, the content is the tabpanel the skip link jumps to;
   - at narrow widths the tabs are the list of a menu button (#screens-menu), closed again by a choice or Escape;
   - a Dash dropdown is reached by its button (the component puts an aria-hidden input in the tab order) and is
     named by the <label for> of its id; a checklist is a group of checkboxes (not a listbox), named the same way;
   - a file upload's hidden input leaves the tab order (its visible button is the tab stop) and gets a name;
   - a curve table can be focused, scrolled and edited with the keyboard (and left with Tab), and is named by its
     curve title;
   - the focus is never dropped to the page body by a change of the page: when the focused element is removed (an
     option of a dropdown whose list closes after a pick, a field of a form rendered again) it goes to its stand-in,
     the dropdown's button or the new element of the same id, as WAI-ARIA's combobox pattern asks.
   The wiring runs again whenever Dash changes the page. */
(function () {
  "use strict";

  function set(el, name, value) {
    if (el.getAttribute(name) !== value) el.setAttribute(name, value);
  }

  function labelFor(id) {
    var labels = document.getElementsByTagName("label");
    for (var i = 0; i < labels.length; i++) {
      if (labels[i].htmlFor === id) {
        if (!labels[i].id) labels[i].id = id + "--label";
        return labels[i];
      }
    }
    return null;
  }

  function tabs() {
    var list = document.getElementById("screens");
    if (!list) return [];
    return Array.prototype.filter.call(list.children, function (c) { return c.classList.contains("tab"); });
  }

  function wireTabs() {
    var list = document.getElementById("screens");
    if (!list) return;
    set(list, "role", "tablist");
    set(list, "aria-label", "Screens");
    var panel = list.parentElement && list.parentElement.querySelector(":scope > .tab-content");
    var selected = null;
    tabs().forEach(function (tab) {
      var on = tab.classList.contains("tab--selected");
      if (on) selected = tab;
      set(tab, "role", "tab");
      set(tab, "aria-selected", on ? "true" : "false");
      set(tab, "tabindex", on ? "0" : "-1");
      set(tab, "aria-controls", "screen-panel");
    });
    if (panel) {
      if (panel.id !== "screen-panel") panel.id = "screen-panel";
      set(panel, "role", "tabpanel");
      set(panel, "tabindex", "-1");
      if (selected) set(panel, "aria-labelledby", selected.id);
    }
    var current = document.getElementById("screens-menu-current");
    if (current && selected && current.textContent !== selected.textContent) current.textContent = selected.textContent;
  }

  function wireDropdowns() {
    document.querySelectorAll(".dash-dropdown-wrapper").forEach(function (wrap) {
      var target = wrap.querySelector(":scope > .dash-dropdown-focus-target");
      var button = wrap.querySelector("button.dash-dropdown");
      if (!target || !button) return;
      if (!target.inert) target.inert = true;  // the button itself takes the focus (and opens on Enter, Space, Down)
      set(button, "tabindex", button.disabled ? "-1" : "0");
      var label = button.id ? labelFor(button.id) : null;
      if (label) {
        var value = document.getElementById(button.id + "-value");
        set(button, "aria-labelledby", label.id + (value ? " " + value.id : ""));
      }
    });
    // a checklist or radio list holds real checkboxes (radio buttons): a group of them, not a listbox of options
    document.querySelectorAll(".dash-checklist[role=listbox], .dash-radioitems[role=listbox]").forEach(function (box) {
      if (!box.querySelector("input[type=checkbox], input[type=radio]")) return;
      set(box, "role", "group");
      box.querySelectorAll(":scope > [role=option]").forEach(function (option) {
        option.removeAttribute("role");
        option.removeAttribute("aria-selected");
      });
    });
    document.querySelectorAll(".dash-checklist[role=group][id], .dash-radioitems[role=group][id]").forEach(function (box) {
      var label = labelFor(box.id);
      if (label) set(box, "aria-labelledby", label.id);
    });
  }

  function wireUploads() {
    document.querySelectorAll("input[type=file]").forEach(function (input) {
      var button = input.parentElement && input.parentElement.querySelector("button");
      if (!button) return;
      set(input, "tabindex", "-1");
      set(input, "aria-label", button.textContent.trim() || "upload a file");
    });
  }

  function wireScrollers() {
    document.querySelectorAll(".dash-spreadsheet-container").forEach(function (box) {
      set(box, "tabindex", "0");
      set(box, "role", "region");
      var block = box.closest(".curve-block");
      var title = block && block.querySelector(".curve-title");
      var group = box.closest(".sub-group");  // front or rear: the same curves of two axles get distinct names
      var where = group && group.querySelector(":scope > h4");
      set(box, "aria-label", (title ? title.textContent.trim() + " " : "") +
          (where ? "(" + where.textContent.trim() + ") " : "") + "table");
      box.querySelectorAll("td.dash-cell input").forEach(function (input) {  // the editor of a cell: its column, row
        var cell = input.closest("td.dash-cell");
        var column = (cell.getAttribute("data-dash-column") || "").split(".").pop();
        set(input, "aria-label", column + ", row " + (Number(cell.getAttribute("data-dash-row")) + 1));
      });
    });
  }

  // The element that has the focus, and where the focus goes should it be removed: the button of the dropdown
  // whose list it is in, else the element that then has its id. A stand-in is sought for a short while only, so
  // that a field rendered much later never takes the focus from where the user has since put it.
  var FOCUS_KEEP_MS = 3000;
  var lastFocus = null, lostAt = 0;
  document.addEventListener("focusin", function (event) {
    var el = event.target;
    var wrap = el.closest && el.closest(".dash-dropdown-wrapper");
    var button = wrap ? wrap.querySelector("button.dash-dropdown[id]") : null;
    if (!button && !el.id) button = document.querySelector("button.dash-dropdown[aria-expanded=true][id]");  // its list
    lastFocus = {el: el, id: button ? button.id : el.id || null};
    lostAt = 0;
  }, true);

  function keepFocus() {
    if (!lastFocus || lastFocus.el.isConnected || !lastFocus.id) return;
    var active = document.activeElement;
    if (active && active !== document.body && active !== document.documentElement) return;
    var now = Date.now();
    if (!lostAt) lostAt = now;
    if (now - lostAt > FOCUS_KEEP_MS) { lastFocus = null; return; }
    var standIn = document.getElementById(lastFocus.id);
    if (standIn && standIn.getClientRects().length > 0 && !standIn.disabled) standIn.focus({preventScroll: true});
  }

  var pending = false;
  function wire() {
    pending = false;
    wireTabs();
    wireDropdowns();
    wireUploads();
    wireScrollers();
    keepFocus();
  }
  function schedule() {
    if (!pending) { pending = true; requestAnimationFrame(wire); }
  }

  function setMenu(open, focusButton) {
    var button = document.getElementById("screens-menu");
    document.documentElement.classList.toggle("menu-open", open);
    if (button) {
      set(button, "aria-expanded", open ? "true" : "false");
      if (focusButton) button.focus();
    }
  }
  function menuShown() {
    var button = document.getElementById("screens-menu");
    return !!button && getComputedStyle(button).display !== "none";
  }

  document.addEventListener("click", function (event) {
    var menu = event.target.closest && event.target.closest("#screens-menu");
    if (menu) {
      var open = !document.documentElement.classList.contains("menu-open");
      setMenu(open, false);
      if (open) {
        var tab = tabs().filter(function (t) { return t.classList.contains("tab--selected"); })[0] || tabs()[0];
        if (tab) requestAnimationFrame(function () { tab.focus(); });
      }
      return;
    }
    if (event.target.closest && event.target.closest("#screens .tab") && menuShown()) setMenu(false, true);
  });

  // A curve table (dash_table) keeps Tab for moving between its cells even when none is active, which would trap
  // the keyboard: Tab leaves the table (as from a grid), the arrow keys move between cells, Enter or a
  // first arrow key on the focused table makes its first cell the active one.
  document.addEventListener("keydown", function (event) {
    var box = event.target.closest && event.target.closest(".dash-spreadsheet-container");
    if (!box) return;
    if (event.key === "Tab") { event.stopPropagation(); return; }
    if (event.target === box && ["Enter", "ArrowDown", "ArrowRight"].indexOf(event.key) >= 0) {
      var cell = box.querySelector("td.dash-cell");
      if (cell) { event.preventDefault(); event.stopPropagation(); cell.click(); }
    }
  }, true);

  document.addEventListener("keydown", function (event) {
    var tab = event.target.closest && event.target.closest("#screens .tab");
    if (tab) {
      var all = tabs(), i = all.indexOf(tab), next = null;
      if (event.key === "ArrowRight" || event.key === "ArrowDown") next = all[(i + 1) % all.length];
      else if (event.key === "ArrowLeft" || event.key === "ArrowUp") next = all[(i - 1 + all.length) % all.length];
      else if (event.key === "Home") next = all[0];
      else if (event.key === "End") next = all[all.length - 1];
      else if (event.key === "Enter" || event.key === " ") { event.preventDefault(); tab.click(); return; }
      else if (event.key === "Escape" && menuShown()) { setMenu(false, true); return; }
      if (next) {
        event.preventDefault();
        next.focus();
        if (!menuShown()) next.click();  // the tabs follow the focus; in the menu, Enter picks the screen
      }
      return;
    }
    if (event.key === "Escape" && document.documentElement.classList.contains("menu-open")) setMenu(false, true);
  });

  function start() {
    new MutationObserver(schedule).observe(document.body, {
      childList: true, subtree: true, attributes: true, attributeFilter: ["class"],
    });
    schedule();
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();

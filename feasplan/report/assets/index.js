// report.html: sort the table by a column header click or by #sort=KEY (#sort=-KEY: descending).
(function () {
  const table = document.getElementById("problems");
  const heads = Array.from(table.tHead.rows[0].cells);
  function sortBy(th, descending) {
    const col = heads.indexOf(th), numeric = th.dataset.type === "number";
    const value = (row) => {
      const cell = row.cells[col], raw = cell.dataset.sort !== undefined ? cell.dataset.sort : cell.textContent;
      return numeric ? (raw === "" ? NaN : parseFloat(raw)) : raw.toLowerCase();
    };
    const rows = Array.from(table.tBodies[0].rows);
    rows.sort((a, b) => {
      const x = value(a), y = value(b);
      if (numeric) {
        if (isNaN(x) || isNaN(y)) return isNaN(x) - isNaN(y);  // blanks last either way
        return descending ? y - x : x - y;
      }
      return descending ? y.localeCompare(x) : x.localeCompare(y);
    });
    heads.forEach((h) => h.removeAttribute("aria-sort"));
    th.setAttribute("aria-sort", descending ? "descending" : "ascending");
    for (const row of rows) table.tBodies[0].appendChild(row);
  }
  heads.forEach((th) => th.addEventListener("click", () =>
    sortBy(th, th.getAttribute("aria-sort") === "ascending")));
  const key = new URLSearchParams(location.hash.slice(1)).get("sort");
  if (key) {
    const th = heads.find((h) => h.dataset.key === key.replace(/^-/, ""));
    if (th) sortBy(th, key.startsWith("-"));
  }
})();

"""``python -m pipeline report STORE --out DIR``: figures and a claims table from a store."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("report", help="the paper's figures and a claims table from a study store")
    p.add_argument("store", help="Zarr store written by `submit`")
    p.add_argument("--out", required=True, help="output directory (PNG figures and report.md)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..cli import check_directory, check_not_empty
    from ..report import write_report
    from ..store import damaged_store_errors, open_dataset, open_store

    check_not_empty("--out", args.out)  # the option itself first (an empty path is the working directory)
    open_store(args.store)  # a study store of this pipeline's format, else a one-line error
    check_directory("--out", args.out)  # before the store is read
    from pathlib import Path

    from ..cli import UserError

    store, out = Path(args.store).resolve(), Path(args.out).resolve()
    if out == store or store in out.parents:  # the figures would land among the store's arrays (review)
        raise UserError(f"--out {args.out}: is inside the store {args.store}; give a directory outside it")
    with damaged_store_errors(args.store):
        ds = open_dataset(args.store).load()
    page = write_report(ds, args.out)
    print(f"wrote {page} and its figures")
    return 0

// This Source Code Form is subject to the terms of the Mozilla Public
// License, v2.0. If a copy of the MPL was not distributed with this
// file, You can obtain one at http://mozilla.org/MPL/2.0/
//
// This file incorporates work covered by the following copyright and
// permission notice:
//
//   Copyright 2018-2021 Cruise LLC
//
//   This source code is licensed under the Apache License, Version 2.0,
//   found at http://www.apache.org/licenses/LICENSE-2.0
//   You may not use this file except in compliance with the License.
import { useTheme } from "@mui/material";
export const DEFAULT_STUDIO_NODE_PREFIX = "/studio_script/";
export function useJsonTreeTheme() {
    const { palette: { mode, text }, } = useTheme();
    return {
        dark: {
            base00: "transparent",
            base0B: "#ffa657",
            base09: "#7ee787",
            base07: "#79c0ff",
            base08: "#ff7b72",
            base0D: "#79c0ff",
            base03: text.secondary, // item string expanded
        },
        light: {
            base00: "transparent",
            base0B: "#953800",
            base09: "#116329",
            base07: "#0550ae",
            base08: "#cf222e",
            base0D: "#0550ae",
            base03: text.secondary, // item string expanded
        },
    }[mode];
}
export const TAB_PANEL_TYPE = "Tab";

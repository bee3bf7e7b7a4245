import type { BasePlotPath, PlotPath } from "./internalTypes";
import { PANEL_TITLE_CONFIG_KEY } from "../../util/layout";
export type PlotXAxisVal = "timestamp" | "index" | "custom" | "currentCustom";
export declare function plotPathDisplayName(path: Readonly<PlotPath>, index: number): string;
type DeprecatedPlotConfig = {
    showSidebar?: boolean;
    sidebarWidth?: number;
};
export type PlotConfig = DeprecatedPlotConfig & {
    /** @deprecated Replaced by global panel rename functionality https://github.com/foxglove/studio/pull/5225 */
    title?: string;
    paths: PlotPath[];
    minXValue?: number;
    maxXValue?: number;
    minYValue?: string | number;
    maxYValue?: string | number;
    showLegend: boolean;
    legendDisplay: "floating" | "top" | "left" | "none";
    showPlotValuesInLegend: boolean;
    showXAxisLabels: boolean;
    showYAxisLabels: boolean;
    isSynced: boolean;
    xAxisVal: PlotXAxisVal;
    xAxisPath?: BasePlotPath;
    followingViewWidth?: number;
    sidebarDimension: number;
    [PANEL_TITLE_CONFIG_KEY]?: string;
};
export declare const plotableRosTypes: string[];
export {};

import { ChartDataset } from "chart.js";
import { Time } from "@foxglove/rostime";
import { MessagePathDataItem } from "../../components/MessagePathSyntax/useCachedGetMessagePathDataItems";
import { TimestampMethod } from "../../util/time";
export type BasePlotPath = {
    value: string;
    enabled: boolean;
};
export type PlotPath = BasePlotPath & {
    color?: string;
    label?: string;
    timestampMethod: TimestampMethod;
};
export type Datum = {
    x: number;
    y: number;
    receiveTime: Time;
    headerStamp?: Time;
    path: string;
    value: number | bigint | boolean | string;
    constantName?: string;
};
export type DataSet = ChartDataset<"scatter", Datum[]>;
export type PlotDataItem = {
    queriedData: MessagePathDataItem[];
    receiveTime: Time;
    headerStamp?: Time;
};
export type PlotDataByPath = {
    [path: string]: PlotDataItem[][];
};
export declare function isReferenceLinePlotPathType(path: BasePlotPath): boolean;

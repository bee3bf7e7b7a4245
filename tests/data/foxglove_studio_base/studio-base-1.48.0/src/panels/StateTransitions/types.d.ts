import { TimestampMethod } from "../../util/time";
export type StateTransitionPath = {
    color?: string;
    value: string;
    label?: string;
    enabled?: boolean;
    timestampMethod: TimestampMethod;
};
export type StateTransitionConfig = {
    paths: StateTransitionPath[];
    isSynced: boolean;
};
